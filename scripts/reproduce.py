#!/usr/bin/env python
"""Reproduce the paper's Fig. 2 (paper-uniform) or Fig. 3 (paper-clustered) in one command.

The command ``uavsb3-reproduce``, run from a checkout: the code is :mod:`uavsb3.cli.reproduce`.
"""

import sys

from uavsb3.cli.reproduce import main

if __name__ == "__main__":
    sys.exit(main())
