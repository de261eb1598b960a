#!/usr/bin/env python
"""How much of the rollout expert's corrections a student takes in: agreement on held-out fields.

The command ``uavsb3 expert-agreement``, run from a checkout: the code is
:mod:`uavsb3.experiments.expert_agreement`.
"""

import sys

from uavsb3.experiments.expert_agreement import main

if __name__ == "__main__":
    sys.exit(main())
