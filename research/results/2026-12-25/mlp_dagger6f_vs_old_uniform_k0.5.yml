a: runs/research/shipped/mlp_dagger6f-paper-uniform-U4-40-k0.5.zip
b: policies/mlp_dagger-paper-uniform-U4-40-k0.5.zip
seeds: 9000-9039
by_n_uavs:
- n_uavs: 4
  a_coverage:
  - 0.0767
  - 0.0723
  - 0.081
  b_coverage:
  - 0.0742
  - 0.0691
  - 0.0793
  difference:
    mean: 0.0025
    ci_lo: -0.0036
    ci_hi: 0.0086
    wilcoxon_p: 0.3611
    above: 22
    n: 40
- n_uavs: 12
  a_coverage:
  - 0.2563
  - 0.2496
  - 0.263
  b_coverage:
  - 0.2545
  - 0.2486
  - 0.2604
  difference:
    mean: 0.0018
    ci_lo: -0.0051
    ci_hi: 0.0088
    wilcoxon_p: 0.8057
    above: 22
    n: 40
- n_uavs: 24
  a_coverage:
  - 0.4554
  - 0.4429
  - 0.4678
  b_coverage:
  - 0.449
  - 0.4368
  - 0.4613
  difference:
    mean: 0.0063
    ci_lo: -0.0076
    ci_hi: 0.0202
    wilcoxon_p: 0.6179
    above: 19
    n: 40
- n_uavs: 40
  a_coverage:
  - 0.6661
  - 0.6467
  - 0.6855
  b_coverage:
  - 0.6424
  - 0.6266
  - 0.6581
  difference:
    mean: 0.0237
    ci_lo: 0.0041
    ci_hi: 0.0434
    wilcoxon_p: 0.0185
    above: 29
    n: 40
