#!/usr/bin/env python
"""Write a GIF of one episode under a scheduler.

The command ``uavsb3 render``, run from a checkout: the code is :mod:`uavsb3.cli.render_episode`.
"""

import sys

from uavsb3.cli.render_episode import main

if __name__ == "__main__":
    sys.exit(main())
