#!/usr/bin/env python
"""Fine-tune a saved feed-forward clone (a ``scripts/imitate.py`` run folder) with PPO.

The command ``uavsb3 finetune``, run from a checkout: the code is :mod:`uavsb3.cli.finetune`.
"""

import sys

from uavsb3.cli.finetune import main

if __name__ == "__main__":
    sys.exit(main())
