# dual_exit_intents: the dual CNN-LSTM with local intent sharing (obs_intents, a departure from
# the paper's observation: docs/model.md §14.1), improved by expert iteration.
#
# Each UAV acts in the slot's turn order and also observes the actions already chosen this slot
# by the UAVs inside its observation disk. The stages are the uniform U = 12, k = 1 chain of
# dual_exit.yml with what intent sharing needs changed:
# - every stage's scenario has obs_intents (the exit stage takes it from its base's card);
# - the dual is cloned from EPG itself, not distilled from the MLP student (EPG acts in the
#   turn order the student observes; a student teacher would need turns of its own);
# - the expert-iteration teacher is the rollout over EPG (expert=epg_rollout): the rollout over a
#   student plays every UAV of its copies at once, which intent sharing cannot (it refuses).
# Its cards are rows of their own, beside the paper-observation ones, never in their place.
family: dual_exit_intents
description: >-
  With local intent sharing (a departure): DAgger from EPG into the MLP and the dual CNN-LSTM
  students, then expert iteration from the rollout over EPG into the dual (actor update on the
  rollout advantages with a KL trust region)

x-stages:
  intents: &intents {obs_intents: true}

cells:
  - match: {}
    stages:
      - name: mlp_dagger
        kind: imitate
        ships: mlp_dagger_intents
        args: {student: mlp, teacher: epg, rounds: 4, n_envs: 36, epochs_first: 6, epochs: 4,
               epoch_samples: 0, seed: 1, monitor_seeds: 500-503, scenario_set: *intents}
      - name: dual_dagger
        kind: imitate
        ships: dual_dagger_intents
        args: {student: dual, teacher: epg, rounds: 3, n_envs: 24, epochs_first: 6,
               epochs: 3, epoch_samples: 288000, seed: 1, monitor_seeds: 500-507,
               set: {memory: false}, policy_set: {lstm_skip: true}, scenario_set: *intents}
      - name: exit
        kind: exit
        args: {base: "@dual_dagger", monitor_seeds: 500-507,
               set: {expert: epg_rollout, update: advantage, kl_coef: 3.0, iterations: 4,
                     teacher_fields: 8, student_fields: 8, horizon: 10, top_k: 3,
                     max_improved: 2, epochs: 10, epoch_samples: 192000,
                     monitor_expert: false, seed: 11}}
