"""``python -m uavsb3``: the ``uavsb3`` command (:mod:`uavsb3.cli.main`)."""

import sys

from uavsb3.cli.main import main

if __name__ == "__main__":
    sys.exit(main())
