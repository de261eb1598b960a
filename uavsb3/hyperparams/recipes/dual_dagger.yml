# dual_dagger: the paper's dual CNN-LSTM distilled from the MLP student (DAgger, no RL): the
# first two stages of the dual_exit recipe's cell (see dual_exit.yml for the stage format).
# The clustered U = 12, k = 1 dual_exit chain distils from the mlp_exit student instead, so
# that cell lists the uniform chain's two stages itself.
family: dual_dagger
description: DAgger from EPG into the MLP student, then distillation into the dual CNN-LSTM
cells:
  - match: {preset: paper-clustered, k: 1, n_uavs: 12}
    stages:
      - name: mlp_dagger
        kind: imitate
        ships: mlp_dagger
        args: {student: mlp, teacher: epg, rounds: 4, n_envs: 36, epochs_first: 6, epochs: 4,
               epoch_samples: 0, seed: 1, monitor_seeds: 500-503}
      - name: dual_dagger
        kind: imitate
        args: {student: dual, teacher: "@mlp_dagger", rounds: 3, n_envs: 24, epochs_first: 6,
               epochs: 3, epoch_samples: 288000, seed: 1, monitor_seeds: 500-507,
               set: {memory: false}, policy_set: {lstm_skip: true}}
  - match: {preset: paper-uniform, k: 1, train_n_uavs: 4-40}  # its 10-size DAgger stages
    from: dual_exit
    until: dual_dagger_sizes
  - match: {train_n_uavs: 4-40}
    from: dual_exit
    until: dual_dagger
  - match: {preset: paper-uniform}
    from: dual_exit
    until: dual_dagger
  - match: {}
    from: dual_exit
    until: dual_dagger
