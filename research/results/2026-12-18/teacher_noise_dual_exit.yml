teacher: policies/dual_exit-paper-uniform-U12-k1.zip
preset: paper-uniform
n_uavs: 12
charge_kj: 1.0
seeds: 520-551
clean_coverage: 0.4227
clean_share_serve: 0.5383
clean_share_fly: 0.0185
rows:
- noise: random
  eps: 0.003
  coverage: 0.404
  ci95:
  - 0.3966
  - 0.4113
  vs_clean: 0.956
  paired_diff: -0.0187
  paired_ci95:
  - -0.0253
  - -0.0122
  changed_share: 0.00305
  share_serve: 0.5231
  share_charge: 0.4425
  share_fly: 0.0258
  share_rest: 0.0086
  wall_s: 41.4
- noise: random
  eps: 0.01
  coverage: 0.3791
  ci95:
  - 0.3734
  - 0.3848
  vs_clean: 0.897
  paired_diff: -0.0436
  paired_ci95:
  - -0.052
  - -0.0352
  changed_share: 0.01003
  share_serve: 0.5071
  share_charge: 0.4476
  share_fly: 0.0385
  share_rest: 0.0068
  wall_s: 41.6
- noise: random
  eps: 0.03
  coverage: 0.3478
  ci95:
  - 0.3441
  - 0.3516
  vs_clean: 0.823
  paired_diff: -0.0748
  paired_ci95:
  - -0.0814
  - -0.0682
  changed_share: 0.03013
  share_serve: 0.4818
  share_charge: 0.4402
  share_fly: 0.0748
  share_rest: 0.0033
  wall_s: 41.8
