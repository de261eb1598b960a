#!/usr/bin/env python
"""Ship a trained run as a policy: ``policies/<name>.zip`` + ``policies/<name>.json``.

The command ``uavsb3 ship-run``, run from a checkout: the code is :mod:`uavsb3.cli.ship_policy`.
"""

import sys

from uavsb3.cli.ship_policy import main

if __name__ == "__main__":
    sys.exit(main())
