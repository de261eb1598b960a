#!/usr/bin/env python
"""Evaluate one scheduler (a baseline or a saved model) through the one evaluation path.

The command ``uavsb3-evaluate``, run from a checkout: the code is :mod:`uavsb3.cli.evaluate`.
"""

import sys

from uavsb3.cli.evaluate import main

if __name__ == "__main__":
    sys.exit(main())
