#!/usr/bin/env python
"""Clone a teacher (EPG or greedy) into a shared student policy by DAgger; write a run folder.

The command ``uavsb3 imitate``, run from a checkout: the code is :mod:`uavsb3.cli.imitate`.
"""

import sys

from uavsb3.cli.imitate import main

if __name__ == "__main__":
    sys.exit(main())
