#!/usr/bin/env python
"""A run's learning curve from its kept checkpoints, evaluated after the fact.

The command ``uavsb3 curve checkpoint``, run from a checkout: the code is
:mod:`uavsb3.experiments.checkpoint_curve`.
"""

import sys

from uavsb3.experiments.checkpoint_curve import main

if __name__ == "__main__":
    sys.exit(main())
