teacher: epg-raster
preset: paper-uniform
n_uavs: 12
charge_kj: 1.0
seeds: 520-551
clean_coverage: 0.4438
clean_share_serve: 0.5561
clean_share_fly: 0.0178
rows:
- noise: random
  eps: 0.001
  coverage: 0.4342
  ci95:
  - 0.4266
  - 0.4418
  vs_clean: 0.978
  paired_diff: -0.0096
  paired_ci95:
  - -0.0206
  - 0.0014
  changed_share: 0.00104
  share_serve: 0.5589
  share_charge: 0.4256
  share_fly: 0.0154
  share_rest: 0.0002
  wall_s: 15.0
- noise: random
  eps: 0.003
  coverage: 0.4158
  ci95:
  - 0.409
  - 0.4226
  vs_clean: 0.937
  paired_diff: -0.028
  paired_ci95:
  - -0.0383
  - -0.0177
  changed_share: 0.00308
  share_serve: 0.5582
  share_charge: 0.4238
  share_fly: 0.0175
  share_rest: 0.0004
  wall_s: 15.5
- noise: random
  eps: 0.01
  coverage: 0.4096
  ci95:
  - 0.405
  - 0.4142
  vs_clean: 0.923
  paired_diff: -0.0343
  paired_ci95:
  - -0.0454
  - -0.0232
  changed_share: 0.01008
  share_serve: 0.5535
  share_charge: 0.4185
  share_fly: 0.0269
  share_rest: 0.0011
  wall_s: 24.1
- noise: random
  eps: 0.03
  coverage: 0.3948
  ci95:
  - 0.392
  - 0.3976
  vs_clean: 0.89
  paired_diff: -0.049
  paired_ci95:
  - -0.0588
  - -0.0392
  changed_share: 0.03013
  share_serve: 0.5368
  share_charge: 0.4087
  share_fly: 0.051
  share_rest: 0.0035
  wall_s: 34.0
