preset: paper-uniform
n_uavs: 12
charge_kj: 1.0
seeds: 520-527
rows:
- card: runs/s9/ship/mlp_dagger-sw3-paper-uniform-U12-k1.zip
  teacher: epg
  disagreement: 0.23391
  on_hold_labels: 0.01759
  on_switch_labels: 0.91551
  switch_share: 0.24091
  by_kind:
    REST->SERVE: 2.0e-05
    REST->CHARGE: 0.00016
    SERVE->CHARGE: 0.00481
    SERVE->FLY: 0.00789
    CHARGE->REST: 9.0e-05
    CHARGE->SERVE: 0.08375
    CHARGE->FLY: 0.0036
    FLY->REST: 8.0e-05
    FLY->SERVE: 0.12216
    FLY->CHARGE: 0.00375
  coverage: 0.3725
  wall_s: 15.7
