#!/usr/bin/env python
"""Train one learner on one scenario; everything lands in a run folder.

The command ``uavsb3-train``, run from a checkout: the code is :mod:`uavsb3.cli.train`.
"""

import sys

from uavsb3.cli.train import main

if __name__ == "__main__":
    sys.exit(main())
