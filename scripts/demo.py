#!/usr/bin/env python
"""What the project achieves, in a minute or two: a short A2C-LSTM training run, then that
run, the shipped policies, EPG, the rollout scheduler, greedy, always-SERVE and the certified
upper bound on the same fields of ``paper-uniform`` and ``paper-clustered``.

The command ``uavsb3 demo``, run from a checkout: the code is :mod:`uavsb3.experiments.demo`.
"""

import sys

from uavsb3.experiments.demo import main

if __name__ == "__main__":
    sys.exit(main())
