# DRQN baseline (paper ref. [3], with stored state and burn-in), same segment settings as A2CLSTM.
default: &drqn_default
  policy: DualEnergyCnnLstmPolicy
  n_timesteps: 1200000
  n_envs: 4
  learning_rate: 1.0e-3
  buffer_size: 400000          # transitions (= 400 UAV trajectories of 1000 slots)
  learning_starts: 5000
  batch_size: 8
  segment_length: 20
  burn_in: 5
  gamma: 0.99
  tau: 0.005
  train_freq: 10
  gradient_steps: 4
  exploration_fraction: 0.3
  exploration_initial_eps: 1.0
  exploration_final_eps: 0.05
  policy_kwargs:
    lstm_hidden_size: 64
paper-uniform:
  <<: *drqn_default
paper-clustered:
  <<: *drqn_default
