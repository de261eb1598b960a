teacher: epg-raster
preset: paper-uniform
n_uavs: 12
charge_kj: 1.0
seeds: 520-551
clean_coverage: 0.4438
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
  wall_s: 14.1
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
  wall_s: 15.7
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
  wall_s: 16.0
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
  wall_s: 17.0
