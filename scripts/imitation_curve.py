#!/usr/bin/env python
"""Learning curves of behaviour cloning: closed-loop coverage and switch accuracy of each
student against gradient steps, all on the same teacher data, until coverage stops rising.

The command ``uavsb3 curve imitation``, run from a checkout: the code is
:mod:`uavsb3.experiments.imitation_curve`.
"""

import sys

from uavsb3.experiments.imitation_curve import main

if __name__ == "__main__":
    sys.exit(main())
