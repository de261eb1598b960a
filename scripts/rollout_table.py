#!/usr/bin/env python
"""The rollout scheduler against EPG and its own base policy, paired on the same fields.

The command ``uavsb3 table rollout``, run from a checkout: the code is
:mod:`uavsb3.experiments.rollout_table`.
"""

import sys

from uavsb3.experiments.rollout_table import main

if __name__ == "__main__":
    sys.exit(main())
