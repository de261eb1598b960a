algo: a2c_lstm
preset: paper-uniform
seed: 500000
timesteps: 1500000
n_envs: 32
num_envs: 384
torch_threads: 1
command:
- scripts/train.py
- --algo
- a2c_lstm
- --preset
- paper-uniform
- --n-uavs
- '12'
- --charge-kj
- '1'
- --hyperparams
- uavsb3/hyperparams/a2c_lstm_recipe.yml
- --warm-start
- greedy
- --critic-warmup
- '400000'
- --timesteps
- '1500000'
- --seed
- '500000'
- --eval-freq
- '500000'
- --eval-seeds
- '5'
- --set
- warm_start.epochs=2
- --set
- policy_kwargs.lstm_hidden_size=64
- --set
- policy_kwargs.branch_features_dim=64
- --set=policy_kwargs.conv_channels=[16, 32]
- --set
- learning_rate=1e-4
- --set
- critic_learning_rate=5e-4
- --set
- ent_coef=0.001
- --no-progress
started: '2026-12-15T06:43:04'
scenario:
  grid:
  - 10
  - 10
  cell_m: 25.0
  n_uavs: 12
  demand: uniform
  uniform_demand: 2
  stations: null
  n_stations: 5
  slots:
  - 3
  - 9
  battery_kj: 200.0
  initial_positions: random
  initial_battery: full
  serve_kj: 1.0
  fly_kj: 1.0
  charge_kj: 1.0
  service_radius_m: 62.5
  obs_radius_m: 112.5
  obs_own_action: true
  horizon: 1000
  rewards:
    serve_scale: 1.0
    fly: 0.05
    off_grid: -1.0
    no_energy: -1.0
    charge: 1.0
    charge_fail: -0.5
    station_shaping: 0.0
    energy_potential: 2000.0
    shaping_gamma: 0.999
  failures: null
hyperparams:
  policy: DualEnergyCnnLstmPolicy
  n_timesteps: 1500000
  n_envs: 32
  learning_rate: 0.0001
  critic_learning_rate: 0.0005
  buffer_size: 768
  batch_size: 96
  segment_length: 45
  burn_in: 5
  tau: 0.005
  gamma: 0.999
  n_step: 10
  ent_coef: 0.001
  vf_coef: 1.0
  normalize_advantage: true
  reward_scale: 0.02
  learning_starts: 20000
  train_freq: 10
  gradient_steps: -1
  max_grad_norm: 0.5
  policy_kwargs:
    lstm_hidden_size: 64
    branch_features_dim: 64
    conv_channels:
    - 16
    - 32
    features_extractor_kwargs:
      branch_inputs: all
      battery_encoding: thermometer
versions:
  uavsb3: 0.1.0
  python: 3.11.7
  torch: 2.13.0+cpu
  stable_baselines3: 2.9.2
  sb3_contrib: 2.9.2
  gymnasium: 1.4.0
  numpy: 2.4.6
  platform: Linux-6.18.44-fc-v1782-x86_64-with-glibc2.36
warm_start:
  teacher: greedy
  settings:
    rounds: 4
    n_envs: 24
    chunk: 25
    burn_in: 5
    batch_chunks: 16
    epochs_first: 4
    epochs: 2
  critic_warmup: 400000
checkpoint_freq: 150000
