#!/usr/bin/env python
"""Claim (b) on paired fields: the figure's dual CNN-LSTM card against EPG, cell by cell.

Run from a checkout's root: the code is :mod:`uavsb3.experiments.figures.claims_table`.
"""

import sys

from uavsb3.experiments.figures.claims_table import main

if __name__ == "__main__":
    sys.exit(main())
