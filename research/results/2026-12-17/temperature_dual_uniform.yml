policy: policies/dual_exit-paper-uniform-U12-k1.zip
preset: paper-uniform
n_uavs: 12
charge_kj: 1.0
seeds: 520-551
rows:
- temperature: 0.0
  coverage: 0.3784
  ci95:
  - 0.3641
  - 0.3927
  wall_s: 33.2
- temperature: 0.7
  coverage: 0.4105
  ci95:
  - 0.4017
  - 0.4193
  wall_s: 34.5
- temperature: 1.0
  coverage: 0.4227
  ci95:
  - 0.4168
  - 0.4285
  wall_s: 36.0
- temperature: 1.1
  coverage: 0.4214
  ci95:
  - 0.4142
  - 0.4287
  wall_s: 34.7
- temperature: 1.2
  coverage: 0.4287
  ci95:
  - 0.4218
  - 0.4356
  wall_s: 34.9
- temperature: 1.3
  coverage: 0.4253
  ci95:
  - 0.4162
  - 0.4344
  wall_s: 32.4
- temperature: 1.4
  coverage: 0.4248
  ci95:
  - 0.4184
  - 0.4311
  wall_s: 33.4
spread: 0.05030000000000001
