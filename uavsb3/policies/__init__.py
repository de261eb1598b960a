"""Policies: the dual high/low-energy CNN-LSTM trunk (paper §V-A) and its actor-critic policy.

Every actor-critic policy here takes ``action_masks=None`` (docs/obs.md §8,
:mod:`uavsb3.policies.masking`).

``policy_aliases`` maps the string name to the class for our own algorithms (``A2CLSTM``);
sb3-contrib's ``RecurrentPPO`` does not read it, so pass it the class itself.
"""

from uavsb3.policies.dual_energy import DualEnergyCnnLstmPolicy
from uavsb3.policies.masking import (
    MaskableCnnLstmPolicy,
    MaskableMlpLstmPolicy,
    MaskableRecurrentMixin,
    mask_logits,
)
from uavsb3.policies.trunk import (
    DEFAULT_LOW_ENERGY_THRESHOLD,
    DualBranchMlpExtractor,
    DualEnergyExtractor,
    DualLSTM,
    GatedHead,
)

policy_aliases = {"DualEnergyCnnLstmPolicy": DualEnergyCnnLstmPolicy}

__all__ = [
    "DualEnergyCnnLstmPolicy",
    "policy_aliases",
    "MaskableRecurrentMixin",
    "MaskableMlpLstmPolicy",
    "MaskableCnnLstmPolicy",
    "mask_logits",
    "DualEnergyExtractor",
    "DualLSTM",
    "DualBranchMlpExtractor",
    "GatedHead",
    "DEFAULT_LOW_ENERGY_THRESHOLD",
]
