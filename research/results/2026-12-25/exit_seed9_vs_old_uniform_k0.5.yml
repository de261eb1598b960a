a: runs/research/shipped/dual_exit_seed9-paper-uniform-U4-40-k0.5.zip
b: policies/dual_exit-paper-uniform-U4-40-k0.5.zip
seeds: 9000-9039
by_n_uavs:
- n_uavs: 12
  a_coverage:
  - 0.2602
  - 0.2514
  - 0.269
  b_coverage:
  - 0.2681
  - 0.2606
  - 0.2756
  difference:
    mean: -0.0079
    ci_lo: -0.0174
    ci_hi: 0.0016
    wilcoxon_p: 0.1744
    above: 16
    n: 40
- n_uavs: 24
  a_coverage:
  - 0.5062
  - 0.4922
  - 0.5203
  b_coverage:
  - 0.539
  - 0.5273
  - 0.5507
  difference:
    mean: -0.0328
    ci_lo: -0.0473
    ci_hi: -0.0182
    wilcoxon_p: 0.0
    above: 10
    n: 40
