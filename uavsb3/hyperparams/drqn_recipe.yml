# DRQN baseline with the levers of the A2CLSTM recipe: masks (on when the
# env offers them), the energy potential with gamma = shaping gamma = 0.999, the own-last-action
# channels; larger segment batches for speed. `scenario` is applied to the training scenario.
# What DRQN needed to learn at all (docs/drqn.md): n-step targets (n_step 10; one-step targets
# with ~1 update per 2000 transitions kept Q at the one-step reward) and a small energy
# potential (lambda 500 in env units; the A2CLSTM recipe's 2000 makes SERVE cost 0.2 at once
# while a lone server earns nothing, so every UAV rested all episode); 2 gradient steps per
# round, a shorter exploration schedule. It reaches always-SERVE's coverage, not beyond.
default: &drqn_recipe
  policy: DualEnergyCnnLstmPolicy
  n_timesteps: 4000000
  n_envs: 16
  learning_rate: 3.0e-4
  buffer_size: 384000          # transitions = 2 episodes of each of the 192 UAV sub-envs
  learning_starts: 20000
  batch_size: 64
  segment_length: 45
  burn_in: 5
  gamma: 0.999
  n_step: 10
  tau: 0.005
  train_freq: 10
  gradient_steps: 2
  double_q: true
  exploration_fraction: 0.1
  exploration_initial_eps: 1.0
  exploration_final_eps: 0.05
  policy_kwargs:
    lstm_hidden_size: 32
    branch_features_dim: 32
    conv_channels: [8, 16]
    features_extractor_kwargs:
      branch_inputs: all
      battery_encoding: thermometer
  scenario:
    obs_own_action: true
    rewards:                   # the recipe's reward x 0.02 (DRQN has no reward_scale)
      serve_scale: 0.02
      fly: 0.001
      off_grid: -0.02
      no_energy: -0.02
      charge: 0.02
      charge_fail: -0.01
      energy_potential: 10.0   # = 500 x 0.02 (40 = the A2CLSTM recipe's 2000: DRQN rests)
      shaping_gamma: 0.999
paper-uniform:
  <<: *drqn_recipe
paper-clustered:
  <<: *drqn_recipe
# DRQN from EPG demonstrations (DQfD, Hester et al. 2018; docs/drqn.md): drive it with
#   scripts/train.py --algo drqn --warm-start epg --hyperparams uavsb3/hyperparams/drqn_recipe.yml
#       --hyperparams-entry dqfd ...   (or scripts/ship_policies.py --algo drqn --recipe dqfd)
# EPG plays 16 training fields (seeds 100000-100015); DRQN pre-trains on them alone with the
# n-step TD loss plus the large-margin loss (margin 0.8 over the valid actions, each sample
# weighted by freq(a_E)^-0.5: EPG's flights to a station are 1.4 % of its slots) plus L2 1e-5,
# the greedy policy measured on monitor seeds 500-507 every 500 gradient steps, the best
# measurement's weights kept. Rewards x 0.1 (reward_scale): at the env's scale Q grew from 2
# to 18 in 3000 steps of TD on the demonstrations alone and the greedy policy collapsed
# (coverage < 0.04) at 6 of 12 measurements; at 0.1 Q stays near 1.4 and none of 4 did
# (docs/drqn.md). The network also reads its last action and the log-scaled
# battery (the dual students' self features): EPG leaves for a station at 10 kJ, inside one
# thermometer bin. Shorter, fewer segments than the RL recipe: 0.06 s a gradient step on one
# core instead of 0.25. The RL phase after it (a quarter of each batch from the
# demonstrations, epsilon 0.05 -> 0.01) is measured to lose the charging within 250k UAV-steps
# (docs/drqn.md), so n_timesteps is one slot of the 16 x 12 sub-envs, before learning_starts:
# the shipped model is the pre-trained one. No resume checkpoints (checkpoint_freq 0): for
# that one slot they would pickle the replay and the demonstrations, 2.7 GB a run.
dqfd: &dqfd_recipe
  <<: *drqn_recipe
  n_timesteps: 192
  checkpoint_freq: 0
  learning_rate: 1.0e-3
  reward_scale: 0.1           # Q in tenths: the margin 0.8 stays large beside Q (see above)
  batch_size: 32
  segment_length: 20
  burn_in: 5
  exploration_fraction: 0.1
  exploration_initial_eps: 0.05
  exploration_final_eps: 0.01
  demo_margin: 0.8
  demo_weight: 1.0
  demo_l2: 1.0e-5
  demo_fraction: 0.25
  demo_class_power: 0.5
  policy_kwargs:
    lstm_hidden_size: 32
    branch_features_dim: 32
    conv_channels: [8, 16]
    features_extractor_kwargs:
      branch_inputs: all
      battery_encoding: thermometer
      last_action_channel: 7   # obs_own_action (channels 4-6) then obs_last_action (7)
      battery_kj: 200.0
  scenario:
    obs_own_action: true
    obs_last_action: true
    rewards:
      serve_scale: 0.02
      fly: 0.001
      off_grid: -0.02
      no_energy: -0.02
      charge: 0.02
      charge_fail: -0.01
      energy_potential: 10.0
      shaping_gamma: 0.999
  warm_start:
    n_envs: 16
    seed: 1
    pretrain_steps: 3000
    eval_every: 500
    eval_seeds: "500-507"
    keep_best: true
    finetune_eval_freq: 0
# DQfD then DAgger (docs/drqn.md, the DAgger rounds):
#   scripts/ship_policies.py --algo drqn --recipe dqfd_dagger ...
# Round 0 is the dqfd entry's pre-training exactly (EPG on fields 100000-100015, 3000 steps,
# monitor seeds 500-507 every 500 steps, the best kept). Then each of 3 DAgger rounds starts
# from the kept weights, plays 8 new training fields (100016-100023, 100024-100031,
# 100032-100039) with the DRQN's own greedy masked action executed, stores EPG's action at
# each of those states as the label of the large-margin loss (TD uses the executed action
# and its reward), adds them to the demonstrations and pre-trains 500 more steps, measured
# at the end; the best measurement over every round is kept. Fields 100040-100047 (never
# trained on) then measure how many of EPG's labels the kept weights get right on their own
# states.
dqfd_dagger:
  <<: *dqfd_recipe
  warm_start:
    n_envs: 16
    seed: 1
    pretrain_steps: 3000
    eval_every: 500
    eval_seeds: "500-507"
    keep_best: true
    finetune_eval_freq: 0
    dagger_rounds: 3
    dagger_fields: 8
    dagger_steps: 500
    dagger_beta: 0.0
