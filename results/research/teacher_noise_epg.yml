teacher: epg
preset: paper-uniform
n_uavs: 12
charge_kj: 1.0
seeds: 520-551
clean_coverage: 0.4252
rows:
- noise: random
  eps: 0.001
  coverage: 0.4172
  ci95:
  - 0.4098
  - 0.4245
  vs_clean: 0.981
  paired_diff: -0.0081
  paired_ci95:
  - -0.0169
  - 0.0007
  changed_share: 0.00104
  wall_s: 15.4
- noise: random
  eps: 0.003
  coverage: 0.4137
  ci95:
  - 0.4071
  - 0.4203
  vs_clean: 0.973
  paired_diff: -0.0115
  paired_ci95:
  - -0.02
  - -0.003
  changed_share: 0.00308
  wall_s: 15.6
- noise: random
  eps: 0.01
  coverage: 0.4106
  ci95:
  - 0.4061
  - 0.4151
  vs_clean: 0.966
  paired_diff: -0.0146
  paired_ci95:
  - -0.0217
  - -0.0075
  changed_share: 0.01008
  wall_s: 16.3
- noise: random
  eps: 0.03
  coverage: 0.3967
  ci95:
  - 0.3933
  - 0.4001
  vs_clean: 0.933
  paired_diff: -0.0285
  paired_ci95:
  - -0.0367
  - -0.0204
  changed_share: 0.03013
  wall_s: 17.9
