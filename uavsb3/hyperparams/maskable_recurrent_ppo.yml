# MaskableRecurrentPPO (uavsb3.algorithms.ppo_mask_recurrent): sb3-contrib's RecurrentPPO with the action
# masks of docs/obs.md §8, on the paper's dual-energy CNN-LSTM policy. RL-Zoo style: one entry per
# scenario preset, `default` for everything else. `policy`, `n_envs`, `n_timesteps`,
# `use_masking` and `policy_kwargs` are read by uavsb3.training.run; every other key is a
# MaskableRecurrentPPO (= RecurrentPPO) constructor argument.
# Starting values from an early MaskablePPO probe (not tuned for this algorithm yet).
default: &maskable_recurrent_ppo_default
  policy: DualEnergyCnnLstmPolicy
  n_timesteps: 1200000
  n_envs: 8                    # fields; x U = 12 UAVs: 96 sub-envs
  use_masking: true            # false: the paper's penalty form (invalid actions are taken)
  learning_rate: 3.0e-4
  n_steps: 128                 # per sub-env: 128 x 96 = 12288 transitions per rollout
  batch_size: 4096
  n_epochs: 4
  gamma: 0.999                 # long enough for a battery cycle
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.01
  vf_coef: 0.5
  max_grad_norm: 0.5
  policy_kwargs:
    lstm_hidden_size: 64
paper-uniform:
  <<: *maskable_recurrent_ppo_default
paper-clustered:
  <<: *maskable_recurrent_ppo_default
