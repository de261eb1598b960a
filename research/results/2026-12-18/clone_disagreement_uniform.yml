preset: paper-uniform
n_uavs: 12
charge_kj: 1.0
seeds: 520-527
rows:
- card: policies/mlp_dagger-paper-uniform-U12-k1.zip
  teacher: epg
  disagreement: 0.14859
  on_hold_labels: 0.00551
  on_switch_labels: 0.92533
  switch_share: 0.15555
  by_kind:
    REST->SERVE: 2.0e-05
    REST->CHARGE: 0.00889
    REST->FLY: 1.0e-05
    SERVE->CHARGE: 0.00895
    SERVE->FLY: 0.00532
    CHARGE->REST: 1.0e-05
    CHARGE->SERVE: 0.02582
    CHARGE->FLY: 0.00063
    FLY->SERVE: 0.0916
    FLY->CHARGE: 0.00245
  coverage: 0.3802
  wall_s: 22.6
- card: policies/compared/mlp_dagger-raster-paper-uniform-U12-k1.zip
  teacher: epg-raster
  disagreement: 0.13374
  on_hold_labels: 0.00537
  on_switch_labels: 0.91788
  switch_share: 0.14068
  by_kind:
    REST->SERVE: 0.00135
    REST->CHARGE: 0.0028
    REST->FLY: 1.0e-05
    SERVE->CHARGE: 0.01089
    SERVE->FLY: 0.00565
    CHARGE->REST: 1.0e-05
    CHARGE->SERVE: 0.02928
    CHARGE->FLY: 0.00058
    FLY->SERVE: 0.07597
    FLY->CHARGE: 0.00241
  coverage: 0.3831
  wall_s: 18.2
- card: policies/compared/mlp_dagger-oracle-raster-paper-uniform-U12-k1.zip
  teacher: epg-raster
  disagreement: 0.17166
  on_hold_labels: 0.00692
  on_switch_labels: 0.93235
  switch_share: 0.17801
  by_kind:
    REST->SERVE: 0.00067
    REST->CHARGE: 0.00206
    SERVE->CHARGE: 0.0127
    SERVE->FLY: 0.00576
    CHARGE->REST: 2.0e-05
    CHARGE->SERVE: 0.02416
    CHARGE->FLY: 0.00112
    FLY->REST: 1.0e-05
    FLY->SERVE: 0.11282
    FLY->CHARGE: 0.00669
  coverage: 0.372
  wall_s: 19.7
- card: policies/compared/mlp_dagger-async-paper-uniform-U12-k1.zip
  teacher: epg-async
  disagreement: 0.18219
  on_hold_labels: 0.01606
  on_switch_labels: 0.90517
  switch_share: 0.18684
  by_kind:
    REST->SERVE: 0.00044
    REST->CHARGE: 8.0e-05
    REST->FLY: 0.00028
    SERVE->REST: 0.00054
    SERVE->CHARGE: 0.02262
    SERVE->FLY: 0.00915
    CHARGE->REST: 5.0e-05
    CHARGE->SERVE: 0.031
    CHARGE->FLY: 0.00209
    FLY->REST: 0.00026
    FLY->SERVE: 0.09471
    FLY->CHARGE: 0.01143
  coverage: 0.3971
  wall_s: 14.0
- card: policies/dual_exit-paper-uniform-U12-k1.zip
  teacher: epg
  disagreement: 0.16807
  on_hold_labels: 0.03502
  on_switch_labels: 0.81527
  switch_share: 0.17052
  by_kind:
    REST->CHARGE: 0.00019
    SERVE->CHARGE: 0.08401
    SERVE->FLY: 0.01108
    CHARGE->SERVE: 0.0011
    CHARGE->FLY: 4.0e-05
    FLY->SERVE: 0.02679
    FLY->CHARGE: 0.04117
  coverage: 0.4216
  wall_s: 30.8
