preset: paper-uniform
n_uavs: 12
charge_kj: 1.0
seeds: 520-523
per_slot_means:
  epg:
    serving: 6.73
    serving_on_a_shared_cell: 3.172
    satisfied_cells: 41.813
    share_fly: 0.0124
    share_rest: 0.0001
  epg-raster:
    serving: 6.5165
    serving_on_a_shared_cell: 4.729
    satisfied_cells: 46.8305
    share_fly: 0.0312
    share_rest: 0.0
  epg-lookahead:
    serving: 6.6135
    serving_on_a_shared_cell: 4.1935
    satisfied_cells: 46.7463
    share_fly: 0.0224
    share_rest: 0.0
  epg-lookahead-raster:
    serving: 6.4245
    serving_on_a_shared_cell: 4.4815
    satisfied_cells: 48.3852
    share_fly: 0.0402
    share_rest: 0.0
  policies/mlp_dagger-paper-uniform-U12-k1.zip:
    serving: 6.4765
    serving_on_a_shared_cell: 2.1125
    satisfied_cells: 37.777
    share_fly: 0.0172
    share_rest: 0.0421
  policies/compared/mlp_dagger-lookr-paper-uniform-U12-k1.zip:
    serving: 5.5362
    serving_on_a_shared_cell: 2.769
    satisfied_cells: 36.3173
    share_fly: 0.0737
    share_rest: 0.0937
