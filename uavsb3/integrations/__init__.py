"""What other libraries see of uavsb3: registered ids, TorchRL, RLlib (docs/marl_libraries.md).

Importing this package stays cheap (no torch, no TorchRL): :mod:`.registration` needs only
Gymnasium and PettingZoo; the TorchRL face lives in :mod:`uavsb3.integrations.torchrl` and is
imported by name, only when TorchRL is installed (``pip install 'uavsb3[torchrl]'``).
"""

from uavsb3.integrations.registration import ENV_IDS, env_id, register_envs

__all__ = ["ENV_IDS", "env_id", "register_envs"]
