command:
  base: policies/mlp_dagger-paper-uniform-U4-40-k1.zip
  preset: paper-uniform
  charge_kj: 1.0
  n_uavs:
  - 12
  caps:
  - 2
  - 0
  seeds:
  - 530
  - 531
  - 532
  - 533
  - 534
  - 535
  - 536
  - 537
  calib_seeds:
  - 700
  - 701
  out: results/research/rollout_cost_u12.yml
rows:
- n_uavs: 12
  cap: 2
  base: 0.3864
  planner: 0.4169
  battery_value: 11.08
  s_per_episode: 30.0
  rollouts_per_slot: 26.46
  improved_share: 0.1105
- n_uavs: 12
  cap: 0
  base: 0.3864
  planner: 0.4204
  battery_value: 11.08
  s_per_episode: 31.9
  rollouts_per_slot: 39.56
  improved_share: 0.1637
