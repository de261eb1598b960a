#!/usr/bin/env python
"""Train and ship policies: a learned family's recipe from EPG, or one job per (preset, k, algo).

The command ``uavsb3 ship`` (alias ``uavsb3-ship``), run from a checkout: the code is
:mod:`uavsb3.cli.ship_policies`.
"""

import sys

from uavsb3.cli.ship_policies import main

if __name__ == "__main__":
    sys.exit(main())
