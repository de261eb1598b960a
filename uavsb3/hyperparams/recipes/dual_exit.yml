# dual_exit: the paper's dual CNN-LSTM (DualEnergyCnnLstmPolicy) improved by expert iteration.
#
# Every cell starts from EPG alone: DAgger from EPG into the MLP student, that student
# distilled into the dual CNN-LSTM, then expert-iteration stages whose teacher is the rollout
# planner over the MLP student (H 20, top 4 below 0.97) and whose update is A2C's actor update
# on the rollout advantages with a KL trust region (update=advantage). The stages and settings
# are those that made the cards shipped on 2026-12-22 (uniform U = 12, k = 1) and 2026-12-17
# (the others), read from their cards' commands.
#
# A stage is {name, kind, args[, ships]}: kind imitate (uavsb3.training.imitation.imitate),
# exit (uavsb3.training.exit_run.run_expert_iteration) or train (uavsb3.training.run.train);
# "@name" in args is the policy an earlier stage of the same cell built; ships: the family
# whose card this stage's policy also is (the recipe command ships it beside the last stage).
# The first cell whose match fits the command's preset, k and sizes runs.
family: dual_exit
description: >-
  DAgger from EPG into the MLP student, distillation into the dual CNN-LSTM, then expert
  iteration from the rollout planner over the MLP student (actor update on the rollout
  advantages with a KL trust region)

x-stages:
  mlp_dagger_u12: &mlp_dagger_u12
    name: mlp_dagger
    kind: imitate
    ships: mlp_dagger
    args: {student: mlp, teacher: epg, rounds: 4, n_envs: 36, epochs_first: 6, epochs: 4,
           epoch_samples: 0, seed: 1, monitor_seeds: 500-503}
  dual_dagger_u12: &dual_dagger_u12
    name: dual_dagger
    kind: imitate
    ships: dual_dagger
    args: {student: dual, teacher: "@mlp_dagger", rounds: 3, n_envs: 24, epochs_first: 6,
           epochs: 3, epoch_samples: 288000, seed: 1, monitor_seeds: 500-507,
           set: {memory: false}, policy_set: {lstm_skip: true}}
  mlp_dagger_mixed: &mlp_dagger_mixed
    name: mlp_dagger
    kind: imitate
    ships: mlp_dagger
    # 6 fields of each size a round (the hand-made cards had 3): on 2026-12-25 the 3-field
    # rebuild of uniform k = 0.5 trailed the hand-made card at U = 24 (-0.0159 paired on
    # 9000-9039), the 6-field one was level or above at every size (U = 40 +0.0237).
    args: {student: mlp, teacher: epg, rounds: 3, n_envs: 6, epochs_first: 6, epochs: 4,
           epoch_samples: 0, seed: 1, monitor_seeds: 500-503, train_n_uavs: [4, 12, 24, 40]}
  dual_dagger_mixed: &dual_dagger_mixed
    name: dual_dagger
    kind: imitate
    ships: dual_dagger
    args: {student: dual, teacher: "@mlp_dagger", rounds: 3, n_envs: 2, epochs_first: 6,
           epochs: 3, epoch_samples: 288000, seed: 1, monitor_seeds: 500-507,
           set: {memory: false}, policy_set: {lstm_skip: true},
           train_n_uavs: [4, 8, 12, 16, 20, 24, 28, 32, 36, 40]}
  exit_mixed: &exit_mixed
    name: exit
    kind: exit
    args: {base: "@dual_dagger", expert_base: "@mlp_dagger", monitor_seeds: 500-507,
           set: {iterations: 3, teacher_fields: 2, student_fields: 2, epoch_samples: 192000,
                 epochs: 10, update: advantage, kl_coef: 3.0, seed: 8,
                 n_uavs: [4, 12, 24, 40], max_improved: 2}}

cells:
  - match: {preset: paper-uniform, k: 1, n_uavs: 12}
    stages: &uniform_u12
      - *mlp_dagger_u12
      - *dual_dagger_u12
      - name: exit_imitation
        kind: exit
        args: {base: "@dual_dagger", expert_base: "@mlp_dagger", monitor_seeds: 500-507,
               set: {iterations: 3, teacher_fields: 8, student_fields: 8,
                     epoch_samples: 192000, epochs: 2}}
      - name: exit_kl3
        kind: exit
        args: {base: "@exit_imitation", expert_base: "@mlp_dagger", monitor_seeds: 500-507,
               set: {iterations: 4, teacher_fields: 8, student_fields: 8,
                     epoch_samples: 192000, epochs: 10, update: advantage, kl_coef: 3.0,
                     seed: 6}}
      - name: exit_kl05_hint
        kind: exit
        args: {base: "@exit_kl3", expert_base: "@mlp_dagger", monitor_seeds: 500-515,
               set: {iterations: 3, teacher_fields: 8, student_fields: 8,
                     epoch_samples: 192000, epochs: 10, update: advantage, kl_coef: 0.5,
                     seed: 8, hint: epg}}
  - match: {preset: paper-clustered, k: 1, n_uavs: 12}
    stages:
      - *mlp_dagger_u12
      - &mlp_exit_u12
        name: mlp_exit
        kind: exit
        ships: mlp_exit
        args: {base: "@mlp_dagger", monitor_seeds: 500-507,
               set: {iterations: 5, teacher_fields: 8, student_fields: 8}}
      - name: dual_distil
        kind: imitate
        args: {student: dual, teacher: "@mlp_exit", rounds: 3, n_envs: 24, epochs_first: 6,
               epochs: 3, epoch_samples: 288000, seed: 1, monitor_seeds: 500-507,
               set: {memory: false}, policy_set: {lstm_skip: true}}
      - name: exit_kl3
        kind: exit
        args: {base: "@dual_distil", expert_base: "@mlp_dagger", monitor_seeds: 500-507,
               set: {iterations: 4, teacher_fields: 8, student_fields: 8,
                     epoch_samples: 192000, epochs: 10, update: advantage, kl_coef: 3.0,
                     seed: 6}}
  # Mixed-U cells (fields of several swarm sizes every round; the card serves U = 4...40).
  - match: {preset: paper-clustered, k: 2, train_n_uavs: 4-40}
    stages: [*mlp_dagger_mixed, *dual_dagger_mixed, *exit_mixed]
  - match: {preset: paper-clustered, train_n_uavs: 4-40}  # k = 0.5 and 1: one more run
    stages:
      - *mlp_dagger_mixed
      - *dual_dagger_mixed
      - *exit_mixed
      - name: exit_more
        kind: exit
        args: {base: "@exit", expert_base: "@mlp_dagger", monitor_seeds: 500-507,
               set: {iterations: 3, teacher_fields: 2, student_fields: 2,
                     epoch_samples: 192000, epochs: 10, update: advantage, kl_coef: 3.0,
                     seed: 9, n_uavs: [4, 12, 24, 40], max_improved: 2}}
  # uniform k = 1: expert iteration starts from the 6-field students of the other mixed-U
  # cells (its dual_exit and mlp_exit beat the hand-made cards, paired on 9000-9039 on
  # 2026-12-25), but those students themselves trailed this cell's hand-made ones at U = 24
  # (mlp -0.0240, dual -0.0292), which had 2 fields of each of 10 sizes for 4 rounds. That
  # stage (mlp_dagger_sizes, the hand-made command) distils into the dual_dagger card
  # (adopted 2026-12-25); as the mlp_dagger card it lost at U = 24 (-0.0083 [-0.0161,
  # -0.0006]), so the mlp_dagger card comes from the same stage with 4 fields of each size a
  # round (mlp_dagger_sizes4). The other stages keep their keys and ship nothing.
  - match: {preset: paper-uniform, k: 1, train_n_uavs: 4-40}
    stages:
      - {<<: *mlp_dagger_mixed, ships: null}
      - {<<: *dual_dagger_mixed, ships: null}
      - name: mlp_dagger_sizes
        kind: imitate
        args: {student: mlp, teacher: epg, rounds: 4, n_envs: 2, epochs_first: 6, epochs: 4,
               epoch_samples: 0, seed: 1, monitor_seeds: 500-503,
               train_n_uavs: [4, 8, 12, 16, 20, 24, 28, 32, 36, 40]}
      - name: dual_dagger_sizes
        kind: imitate
        ships: dual_dagger
        args: {student: dual, teacher: "@mlp_dagger_sizes", rounds: 3, n_envs: 2,
               epochs_first: 6, epochs: 3, epoch_samples: 288000, seed: 1,
               monitor_seeds: 500-507, set: {memory: false}, policy_set: {lstm_skip: true},
               train_n_uavs: [4, 8, 12, 16, 20, 24, 28, 32, 36, 40]}
      - name: mlp_dagger_sizes4
        kind: imitate
        ships: mlp_dagger
        args: {student: mlp, teacher: epg, rounds: 4, n_envs: 4, epochs_first: 6, epochs: 4,
               epoch_samples: 0, seed: 1, monitor_seeds: 500-503,
               train_n_uavs: [4, 8, 12, 16, 20, 24, 28, 32, 36, 40]}
      - *exit_mixed
  - match: {preset: paper-uniform, train_n_uavs: 4-40}
    stages: [*mlp_dagger_mixed, *dual_dagger_mixed, *exit_mixed]
  # Specialists at U = 24 and 40 (one swarm size, any preset and k): the mixed-U cells'
  # stages with as many fields a round, all of the one size, to measure what training across
  # sizes costs a cell (mixed U: mlp_dagger 6 fields x 4 sizes, dual_dagger 2 x 10, exit
  # 2 + 2 x 4).
  - match: {n_uavs: 24}
    stages:
      - &specialist_mlp
        name: mlp_dagger
        kind: imitate
        ships: mlp_dagger
        args: {student: mlp, teacher: epg, rounds: 3, n_envs: 24, epochs_first: 6, epochs: 4,
               epoch_samples: 0, seed: 1, monitor_seeds: 500-503}
      - &specialist_dual
        name: dual_dagger
        kind: imitate
        ships: dual_dagger
        args: {student: dual, teacher: "@mlp_dagger", rounds: 3, n_envs: 20, epochs_first: 6,
               epochs: 3, epoch_samples: 288000, seed: 1, monitor_seeds: 500-507,
               set: {memory: false}, policy_set: {lstm_skip: true}}
      - &specialist_exit
        name: exit
        kind: exit
        args: {base: "@dual_dagger", expert_base: "@mlp_dagger", monitor_seeds: 500-507,
               set: {iterations: 3, teacher_fields: 8, student_fields: 8,
                     epoch_samples: 192000, epochs: 10, update: advantage, kl_coef: 3.0,
                     seed: 8, max_improved: 2}}
      # At U = 24 the rollout over the MLP student is below EPG (0.7105 against 0.7203 on the
      # monitor fields, 2026-12-25), the rollout over EPG above it (+0.0711 on 9600-9607,
      # results/epg_rollout.md): expert iteration goes on from the rollout over EPG. 4 + 4
      # fields an iteration (the 2 + 2 of the 2026-12-24 probe from the mixed-U card gained
      # +0.0068, research/LOG.md) and 16 monitor fields to pick the iteration.
      - name: exit_epgr
        kind: exit
        args: {base: "@exit", monitor_seeds: 500-515,
               set: {expert: epg_rollout, update: advantage, kl_coef: 3.0, iterations: 3,
                     teacher_fields: 4, student_fields: 4, horizon: 10, top_k: 3,
                     max_improved: 2, epochs: 10, epoch_samples: 192000,
                     monitor_expert: false, seed: 11}}
  - match: {n_uavs: 40}
    stages: [*specialist_mlp, *specialist_dual, *specialist_exit]
  # Any other specialist cell (one U, any preset and k): the uniform U = 12, k = 1 chain.
  - match: {}
    stages: *uniform_u12
