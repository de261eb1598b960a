policy: runs/u40/ship/mlp_dagger-paper-uniform-U40-k1.zip
preset: paper-uniform
n_uavs: 40
charge_kj: 1.0
seeds: 520-535
rows:
- temperature: 0.0
  coverage: 0.5698
  ci95:
  - 0.5342
  - 0.6055
  wall_s: 12.2
- temperature: 0.5
  coverage: 0.8044
  ci95:
  - 0.7771
  - 0.8317
  wall_s: 12.5
- temperature: 1.0
  coverage: 0.9147
  ci95:
  - 0.898
  - 0.9313
  wall_s: 13.4
- temperature: 1.2
  coverage: 0.8674
  ci95:
  - 0.8472
  - 0.8877
  wall_s: 12.9
- temperature: 1.5
  coverage: 0.6821
  ci95:
  - 0.6429
  - 0.7213
  wall_s: 13.1
spread: 0.3449
