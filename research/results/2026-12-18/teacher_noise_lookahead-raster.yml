teacher: epg-lookahead-raster
preset: paper-uniform
n_uavs: 12
charge_kj: 1.0
seeds: 520-551
clean_coverage: 0.4805
clean_share_serve: 0.5498
clean_share_fly: 0.0244
rows:
- noise: random
  eps: 0.001
  coverage: 0.4803
  ci95:
  - 0.4742
  - 0.4863
  vs_clean: 1.0
  paired_diff: -0.0002
  paired_ci95:
  - -0.0057
  - 0.0053
  changed_share: 0.00104
  share_serve: 0.5469
  share_charge: 0.4247
  share_fly: 0.0283
  share_rest: 0.0002
  wall_s: 16.3
- noise: random
  eps: 0.003
  coverage: 0.4746
  ci95:
  - 0.4699
  - 0.4793
  vs_clean: 0.988
  paired_diff: -0.0059
  paired_ci95:
  - -0.0129
  - 0.0011
  changed_share: 0.00308
  share_serve: 0.5378
  share_charge: 0.4233
  share_fly: 0.0385
  share_rest: 0.0003
  wall_s: 26.2
- noise: random
  eps: 0.01
  coverage: 0.4634
  ci95:
  - 0.46
  - 0.4668
  vs_clean: 0.964
  paired_diff: -0.0171
  paired_ci95:
  - -0.0236
  - -0.0106
  changed_share: 0.01008
  share_serve: 0.5191
  share_charge: 0.4173
  share_fly: 0.0625
  share_rest: 0.0011
  wall_s: 35.8
- noise: random
  eps: 0.03
  coverage: 0.4064
  ci95:
  - 0.4025
  - 0.4104
  vs_clean: 0.846
  paired_diff: -0.0741
  paired_ci95:
  - -0.0814
  - -0.0668
  changed_share: 0.03013
  share_serve: 0.4661
  share_charge: 0.4094
  share_fly: 0.1211
  share_rest: 0.0034
  wall_s: 28.3
