policy: policies/dual_exit-paper-uniform-U12-k1.zip
seeds: 520-535
rows:
- sampler: iid
  coverage: 0.4253
  ci95:
  - 0.4113
  - 0.4392
  wall_s: 80.2
- sampler: ar1:0.5
  coverage: 0.4234
  ci95:
  - 0.4099
  - 0.4369
  wall_s: 75.4
  minus_iid:
    mean: -0.0019
    ci95:
    - -0.0165
    - 0.0127
    wilcoxon_p: 0.78
    fields_above: 8/16
- sampler: ar1:0.9
  coverage: 0.4069
  ci95:
  - 0.3959
  - 0.4179
  wall_s: 77.8
  minus_iid:
    mean: -0.0183
    ci95:
    - -0.0335
    - -0.0031
    wilcoxon_p: 0.018
    fields_above: 3/16
- sampler: cell
  coverage: 0.4051
  ci95:
  - 0.3872
  - 0.4231
  wall_s: 79.0
  minus_iid:
    mean: -0.0201
    ci95:
    - -0.0362
    - -0.0041
    wilcoxon_p: 0.021
    fields_above: 4/16
- sampler: swarm
  coverage: 0.3953
  ci95:
  - 0.3736
  - 0.417
  wall_s: 100.3
  minus_iid:
    mean: -0.03
    ci95:
    - -0.056
    - -0.004
    wilcoxon_p: 0.029
    fields_above: 5/16
- sampler: swarm-strat
  coverage: 0.4229
  ci95:
  - 0.414
  - 0.4318
  wall_s: 123.2
  minus_iid:
    mean: -0.0024
    ci95:
    - -0.0157
    - 0.011
    wilcoxon_p: 0.78
    fields_above: 8/16
- sampler: cell-strat
  coverage: 0.4259
  ci95:
  - 0.4154
  - 0.4365
  wall_s: 90.9
  minus_iid:
    mean: 0.0007
    ci95:
    - -0.0098
    - 0.0111
    wilcoxon_p: 0.98
    fields_above: 8/16
