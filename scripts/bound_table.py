#!/usr/bin/env python
"""Tabulate the certified coverage upper bound for the paper's scenarios.

The command ``uavsb3 table bound``, run from a checkout: the code is
:mod:`uavsb3.experiments.bound_table`.
"""

import sys

from uavsb3.experiments.bound_table import main

if __name__ == "__main__":
    sys.exit(main())
