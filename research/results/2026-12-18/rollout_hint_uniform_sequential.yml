base: policies/mlp_dagger-paper-uniform-U12-k1.zip
preset: paper-uniform
n_uavs: 12
charge_kj: 1.0
seeds: 500-507
mode: sequential
battery_value: 11.755
rows:
- planner: no hint
  coverage: 0.4498
  ci95:
  - 0.4416
  - 0.4579
  improved_share: 0.0597
  hinted_share: 0.0
  hint_taken_of_hinted: 0.0
  rollouts_per_episode: 2007
  s_per_episode: 23.1
- planner: hint epg
  coverage: 0.4595
  ci95:
  - 0.4481
  - 0.4709
  improved_share: 0.1255
  hinted_share: 0.0701
  hint_taken_of_hinted: 0.2035
  rollouts_per_episode: 3727
  s_per_episode: 48.2
hint_minus_no_hint:
  mean: 0.009704999999999998
  ci_lo: -0.004300159619437265
  ci_hi: 0.02371015961943726
  wilcoxon_p: 0.109375
  above: 5.0
  n: 8.0
