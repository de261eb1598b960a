#!/usr/bin/env python
"""One Markdown table of the shipped policies, from their cards (``policies/*.json``):
coverage with its 95 % interval on the evaluation seeds beside EPG and greedy on the same
seeds, the warm start, UAV-steps, wall time and the per-U rows; then, for every (family,
preset, k) with both a policy trained at U = 12 and one trained on fields of mixed U
(``train_n_uavs`` on its card; looked for in ``policies/`` and ``policies/compared/``), the
two side by side at each U of their size rows (``--sizes`` when shipped) with EPG. Example::

The command ``uavsb3 table policy``, run from a checkout: the code is
:mod:`uavsb3.experiments.policy_table`.
"""

import sys

from uavsb3.experiments.policy_table import main

if __name__ == "__main__":
    sys.exit(main())
