#!/usr/bin/env python
"""Expert iteration from the rollout planner into a shipped student; or the iteration table.

The command ``uavsb3 exit``, run from a checkout: the code is :mod:`uavsb3.cli.exit`.
"""

import sys

from uavsb3.cli.exit import main

if __name__ == "__main__":
    sys.exit(main())
