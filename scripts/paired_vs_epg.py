#!/usr/bin/env python
"""Shipped policies against EPG, paired on the same fields.

The command ``uavsb3 table paired-vs-epg``, run from a checkout: the code is
:mod:`uavsb3.experiments.paired_vs_epg`.
"""

import sys

from uavsb3.experiments.paired_vs_epg import main

if __name__ == "__main__":
    sys.exit(main())
