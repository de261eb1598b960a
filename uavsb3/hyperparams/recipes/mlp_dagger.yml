# mlp_dagger: the MLP student cloned from EPG by DAgger (a MaskablePPO model, no RL).
# Its stage is the first stage of the dual_exit recipe's matching cell, so both commands build
# it once (same stage key); see dual_exit.yml for the stage format.
family: mlp_dagger
description: DAgger from EPG into the MLP student
cells:
  - match: {preset: paper-uniform, k: 1, train_n_uavs: 4-40}  # its 10-size DAgger stage
    from: dual_exit
    until: mlp_dagger_sizes4
  - match: {train_n_uavs: 4-40}
    from: dual_exit
    until: mlp_dagger
  - match: {}
    from: dual_exit
    until: mlp_dagger
