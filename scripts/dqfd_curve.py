#!/usr/bin/env python
"""Learning curves of DRQN from demonstrations (DQfD) from run folders' ``warm_start.yml``.

The command ``uavsb3 curve dqfd``, run from a checkout: the code is
:mod:`uavsb3.experiments.dqfd_curve`.
"""

import sys

from uavsb3.experiments.dqfd_curve import main

if __name__ == "__main__":
    sys.exit(main())
