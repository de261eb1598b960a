preset: paper-uniform
n_uavs: 12
charge_kj: 1.0
seeds: 500-507
p_sure: 0.97
rows:
- policy: policies/mlp_exit-paper-uniform-U12-k1.zip
  coverage: 0.419
  ci95:
  - 0.4038
  - 0.4341
  entropy: 0.1143
  top_probability: 0.957
  uncertain_share: 0.126
  uav_slots: 96000
- policy: runs/exit/mlp-uniform-n4/latest.zip
  coverage: 0.3935
  ci95:
  - 0.3821
  - 0.4048
  entropy: 0.1627
  top_probability: 0.9342
  uncertain_share: 0.1807
  uav_slots: 96000
