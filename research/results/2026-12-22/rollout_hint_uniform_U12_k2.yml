base: policies/mlp_dagger-paper-uniform-U4-40-k2.zip
preset: paper-uniform
n_uavs: 12
charge_kj: 2.0
seeds: 500-507
mode: independent
battery_value: 11.377
rows:
- planner: no hint
  coverage: 0.5067
  ci95:
  - 0.4866
  - 0.5268
  improved_share: 0.2169
  hinted_share: 0.0
  hint_taken_of_hinted: 0.0
  rollouts_per_episode: 6432
  s_per_episode: 17.7
- planner: hint epg
  coverage: 0.5273
  ci95:
  - 0.4885
  - 0.5661
  improved_share: 0.3723
  hinted_share: 0.2393
  hint_taken_of_hinted: 0.2436
  rollouts_per_episode: 11043
  s_per_episode: 15.4
hint_minus_no_hint:
  mean: 0.020569999999999998
  ci_lo: -0.008610725209790986
  ci_hi: 0.049750725209790986
  wilcoxon_p: 0.1953125
  above: 6.0
  n: 8.0
