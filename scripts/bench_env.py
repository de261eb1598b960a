#!/usr/bin/env python
"""Environment throughput, measured side by side in one run.

The command ``uavsb3 bench env``, run from a checkout: the code is
:mod:`uavsb3.experiments.bench_env`.
"""

import sys

from uavsb3.experiments.bench_env import main

if __name__ == "__main__":
    sys.exit(main())
