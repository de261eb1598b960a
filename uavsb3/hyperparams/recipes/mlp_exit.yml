# mlp_exit: the MLP student improved by expert iteration (the rollout planner over the current
# student at U = 12; over the fixed DAgger student, with the advantage update, for mixed U).
# See dual_exit.yml for the stage format.
family: mlp_exit
description: DAgger from EPG into the MLP student, then expert iteration into it
cells:
  - match: {train_n_uavs: 4-40}
    from: dual_exit
    until: mlp_dagger
    then:
      - name: mlp_exit
        kind: exit
        args: {base: "@mlp_dagger", expert_base: "@mlp_dagger", monitor_seeds: 500-507,
               set: {iterations: 3, teacher_fields: 2, student_fields: 2, epoch_samples: 192000,
                     epochs: 10, update: advantage, kl_coef: 3.0, seed: 8,
                     n_uavs: [4, 12, 24, 40], max_improved: 2}}
  - match: {n_uavs: 24}  # the specialists of dual_exit.yml: the mixed-U settings, one size
    from: dual_exit
    until: mlp_dagger
    then: &specialist
      - name: mlp_exit
        kind: exit
        args: {base: "@mlp_dagger", expert_base: "@mlp_dagger", monitor_seeds: 500-507,
               set: {iterations: 3, teacher_fields: 8, student_fields: 8, epoch_samples: 192000,
                     epochs: 10, update: advantage, kl_coef: 3.0, seed: 8, max_improved: 2}}
  - match: {n_uavs: 40}
    from: dual_exit
    until: mlp_dagger
    then: *specialist
  - match: {}
    from: dual_exit
    until: mlp_dagger
    then:
      - name: mlp_exit
        kind: exit
        args: {base: "@mlp_dagger", monitor_seeds: 500-507,
               set: {iterations: 5, teacher_fields: 8, student_fields: 8}}
