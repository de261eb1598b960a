#!/usr/bin/env python
"""Measure imitation run folders (``scripts/imitate.py``) beside EPG and greedy, on the same
evaluation seeds: ``results/imitation.csv`` + ``results/imitation.md``.

The command ``uavsb3 table imitation``, run from a checkout: the code is
:mod:`uavsb3.experiments.imitation_table`.
"""

import sys

from uavsb3.experiments.imitation_table import main

if __name__ == "__main__":
    sys.exit(main())
