algo: drqn
preset: paper-uniform
seed: 500000
timesteps: 1500000
n_envs: 16
num_envs: 192
torch_threads: 1
command:
- scripts/train.py
- --algo
- drqn
- --preset
- paper-uniform
- --n-uavs
- '12'
- --charge-kj
- '1'
- --hyperparams
- uavsb3/hyperparams/drqn_recipe.yml
- --timesteps
- '1500000'
- --seed
- '500000'
- --eval-freq
- '500000'
- --eval-seeds
- '5'
- --run-dir
- runs/drqn-paper-uniform
- --no-progress
started: '2026-12-15T06:47:53'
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
    serve_scale: 0.02
    fly: 0.001
    off_grid: -0.02
    no_energy: -0.02
    charge: 0.02
    charge_fail: -0.01
    station_shaping: 0.0
    energy_potential: 40.0
    shaping_gamma: 0.999
  failures: null
hyperparams:
  policy: DualEnergyCnnLstmPolicy
  n_timesteps: 1500000
  n_envs: 16
  learning_rate: 0.0003
  buffer_size: 384000
  learning_starts: 20000
  batch_size: 64
  segment_length: 45
  burn_in: 5
  gamma: 0.999
  tau: 0.005
  train_freq: 10
  gradient_steps: 1
  double_q: true
  exploration_fraction: 0.3
  exploration_initial_eps: 1.0
  exploration_final_eps: 0.02
  policy_kwargs:
    lstm_hidden_size: 32
    branch_features_dim: 32
    conv_channels:
    - 8
    - 16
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
warm_start: null
checkpoint_freq: 150000
