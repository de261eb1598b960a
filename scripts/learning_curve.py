#!/usr/bin/env python
"""Learning curves from run folders: ``eval/coverage_ratio`` (the BaselineEvalCallback of
``scripts/train.py``) against UAV-steps, with EPG and greedy on the same seeds as flat lines.

The command ``uavsb3 curve learning``, run from a checkout: the code is
:mod:`uavsb3.experiments.learning_curve`.
"""

import sys

from uavsb3.experiments.learning_curve import main

if __name__ == "__main__":
    sys.exit(main())
