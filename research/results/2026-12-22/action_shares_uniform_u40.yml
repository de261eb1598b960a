policy:
  coverage_ratio: 0.9208
  residual_energy_ratio: 0.6248
  share_rest: 0.0524
  share_serve: 0.4416
  share_charge: 0.4311
  share_fly: 0.075
  no_energy_count: 0.0
  off_grid_count: 0.0
  charge_fail_count: 99.8333
preset: paper-uniform
n_uavs: 40
charge_kj: 1.0
seeds: 500-505
epg:
  coverage_ratio: 0.9793
  residual_energy_ratio: 0.6087
  share_rest: 0.1663
  share_serve: 0.4331
  share_charge: 0.3734
  share_fly: 0.0272
  no_energy_count: 0.0
  off_grid_count: 0.0
  charge_fail_count: 0.0
