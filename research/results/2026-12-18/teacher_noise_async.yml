teacher: epg-async
preset: paper-uniform
n_uavs: 12
charge_kj: 1.0
seeds: 520-551
clean_coverage: 0.4268
clean_share_serve: 0.5563
clean_share_fly: 0.0178
rows:
- noise: random
  eps: 0.001
  coverage: 0.4216
  ci95:
  - 0.4138
  - 0.4295
  vs_clean: 0.988
  paired_diff: -0.0051
  paired_ci95:
  - -0.0131
  - 0.0028
  changed_share: 0.00104
  share_serve: 0.5567
  share_charge: 0.4248
  share_fly: 0.0177
  share_rest: 0.0008
  wall_s: 21.8
- noise: random
  eps: 0.003
  coverage: 0.4182
  ci95:
  - 0.4123
  - 0.4241
  vs_clean: 0.98
  paired_diff: -0.0086
  paired_ci95:
  - -0.0155
  - -0.0016
  changed_share: 0.00308
  share_serve: 0.556
  share_charge: 0.4229
  share_fly: 0.0201
  share_rest: 0.001
  wall_s: 13.6
- noise: random
  eps: 0.01
  coverage: 0.4083
  ci95:
  - 0.4044
  - 0.4122
  vs_clean: 0.957
  paired_diff: -0.0184
  paired_ci95:
  - -0.0252
  - -0.0116
  changed_share: 0.01008
  share_serve: 0.5496
  share_charge: 0.418
  share_fly: 0.0305
  share_rest: 0.002
  wall_s: 14.7
- noise: random
  eps: 0.03
  coverage: 0.3912
  ci95:
  - 0.389
  - 0.3934
  vs_clean: 0.917
  paired_diff: -0.0356
  paired_ci95:
  - -0.0419
  - -0.0292
  changed_share: 0.03013
  share_serve: 0.5312
  share_charge: 0.4073
  share_fly: 0.0565
  share_rest: 0.0049
  wall_s: 16.9
