#!/usr/bin/env python
"""One Markdown table of the shipped policies, from their cards (``policies/*.json``).

The command ``uavsb3 table policy``, run from a checkout: the code is
:mod:`uavsb3.experiments.policy_table`.
"""

import sys

from uavsb3.experiments.policy_table import main

if __name__ == "__main__":
    sys.exit(main())
