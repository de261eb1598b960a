#!/usr/bin/env python
"""PPO with RLlib on the UAV fields, one policy shared by every UAV (``make install-rllib``
builds the venv it needs; RLlib pins another Gymnasium than the project's venv).

The code is :mod:`uavsb3.integrations.rllib`.
"""

import sys

from uavsb3.integrations.rllib import main

if __name__ == "__main__":
    sys.exit(main())
