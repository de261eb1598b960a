#!/usr/bin/env python
"""Tabulate the baselines (EPG, greedy, random, always-serve) beside the certified bound.

The command ``uavsb3 table baseline``, run from a checkout: the code is
:mod:`uavsb3.experiments.baseline_table`.
"""

import sys

from uavsb3.experiments.baseline_table import main

if __name__ == "__main__":
    sys.exit(main())
