#!/usr/bin/env python
"""Training throughput of A2CLSTM on this CPU: the paper's settings (before) and the recipe's
fast settings (after) side by side, and the ratio each lever gives on the way.

The command ``uavsb3 bench train``, run from a checkout: the code is
:mod:`uavsb3.experiments.bench_train`.
"""

import sys

from uavsb3.experiments.bench_train import main

if __name__ == "__main__":
    sys.exit(main())
