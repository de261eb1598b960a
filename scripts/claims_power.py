#!/usr/bin/env python
"""How many paired fields claim (b) needs: the spread of dual − EPG in the committed sweep.

Run from a checkout's root: the code is :mod:`uavsb3.experiments.figures.claims_power`.
"""

import sys

from uavsb3.experiments.figures.claims_power import main

if __name__ == "__main__":
    sys.exit(main())
