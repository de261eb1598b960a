#!/usr/bin/env python
"""The rollout teacher's labels per second, today's computation and the fast engine side by
side, with both planners' coverage on the same fields.

The code is :mod:`uavsb3.experiments.bench_rollout`.
"""

import sys

from uavsb3.experiments.bench_rollout import main

if __name__ == "__main__":
    sys.exit(main())
