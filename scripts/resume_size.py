#!/usr/bin/env python
"""Size of a DQfD run's resume state, the layout before 2026-12-24 beside today's.

The code is :mod:`uavsb3.experiments.resume_size`.
"""

import sys

from uavsb3.experiments.resume_size import main

if __name__ == "__main__":
    sys.exit(main())
