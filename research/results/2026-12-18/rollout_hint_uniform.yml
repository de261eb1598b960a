base: policies/mlp_dagger-paper-uniform-U12-k1.zip
preset: paper-uniform
n_uavs: 12
charge_kj: 1.0
seeds: 500-507
battery_value: 11.755
rows:
- planner: no hint
  coverage: 0.4342
  ci95:
  - 0.42
  - 0.4484
  improved_share: 0.0667
  hinted_share: 0.0
  hint_taken_of_hinted: 0.0
  rollouts_per_episode: 2235
  s_per_episode: 59.6
- planner: hint epg
  coverage: 0.4635
  ci95:
  - 0.4537
  - 0.4733
  improved_share: 0.1052
  hinted_share: 0.0547
  hint_taken_of_hinted: 0.2452
  rollouts_per_episode: 3243
  s_per_episode: 39.5
hint_minus_no_hint:
  mean: 0.029281249999999988
  ci_lo: 0.011994817723168592
  ci_hi: 0.04656768227683138
  wilcoxon_p: 0.015625
  above: 7.0
  n: 8.0
