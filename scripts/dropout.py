#!/usr/bin/env python
"""UAV drop-out: the shipped policies, EPG and greedy with UAVs failing at mid-episode.

The command ``uavsb3 dropout``, run from a checkout: the code is :mod:`uavsb3.experiments.dropout`.
"""

import sys

from uavsb3.experiments.dropout import main

if __name__ == "__main__":
    sys.exit(main())
