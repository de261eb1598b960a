# sb3-contrib RecurrentPPO with the paper's dual-energy CNN-LSTM policy (passed as a class).
default: &recurrent_ppo_default
  policy: DualEnergyCnnLstmPolicy
  n_timesteps: 1200000
  n_envs: 4
  learning_rate: 3.0e-4
  n_steps: 128                 # per sub-env: 128 x 48 sub-envs = 6144 transitions per rollout
  batch_size: 1536
  n_epochs: 4
  gamma: 0.99
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.01
  vf_coef: 0.5
  max_grad_norm: 0.5
  policy_kwargs:
    lstm_hidden_size: 64
paper-uniform:
  <<: *recurrent_ppo_default
paper-clustered:
  <<: *recurrent_ppo_default
