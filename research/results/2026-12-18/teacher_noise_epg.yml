teacher: epg
preset: paper-uniform
n_uavs: 12
charge_kj: 1.0
seeds: 520-551
clean_coverage: 0.4252
clean_share_serve: 0.5607
clean_share_fly: 0.0128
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
  share_serve: 0.5598
  share_charge: 0.4256
  share_fly: 0.0144
  share_rest: 0.0002
  wall_s: 13.3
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
  share_serve: 0.5582
  share_charge: 0.4245
  share_fly: 0.017
  share_rest: 0.0003
  wall_s: 14.9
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
  share_serve: 0.5534
  share_charge: 0.4187
  share_fly: 0.0268
  share_rest: 0.0011
  wall_s: 34.8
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
  share_serve: 0.538
  share_charge: 0.4082
  share_fly: 0.0503
  share_rest: 0.0035
  wall_s: 33.1
