# drqn: the DRQN (the paper's DRQN baseline's network, dual high/low-energy Q-heads) from EPG
# demonstrations by DQfD (Hester et al. 2018), at k = 1 on uniform demand with DAgger rounds
# labelled by EPG. The settings are the shipped cards' commands. Stage kind train runs
# uavsb3.training.run.train with the package's hyperparameter file and entry.
family: drqn
description: DRQN pre-trained on EPG's demonstrations by DQfD, then RL with them
cells:
  - match: {preset: paper-uniform, k: 1}
    stages:
      - name: drqn
        kind: train
        args: {algo: drqn, hyperparams: drqn_recipe.yml, hyperparams_entry: dqfd_dagger,
               seed: 200000, warm_start: epg}
  - match: {preset: paper-uniform, k: 0.5}
    stages:
      - name: drqn
        kind: train
        args: {algo: drqn, hyperparams: drqn_recipe.yml, hyperparams_entry: dqfd,
               seed: 200000, warm_start: epg,
               set: {warm_start.n_envs: 32, warm_start.pretrain_steps: 6000}}
  - match: {preset: paper-clustered, k: 0.5}
    stages:
      - name: drqn
        kind: train
        args: {algo: drqn, hyperparams: drqn_recipe.yml, hyperparams_entry: dqfd,
               seed: 200001, warm_start: epg, set: {warm_start.teacher: greedy}}
  - match: {}
    stages:
      - name: drqn
        kind: train
        args: {algo: drqn, hyperparams: drqn_recipe.yml, hyperparams_entry: dqfd,
               seed: 200000, warm_start: epg, set: {warm_start.teacher: greedy}}
