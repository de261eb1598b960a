a: runs/research/shipped/dual_exit_seed9-paper-uniform-U4-40-k0.5.zip
b: policies/stages/paper-uniform-U4-40-k0.5/exit-acea80becd8b/policy.zip
seeds: 9000-9039
by_n_uavs:
- n_uavs: 12
  a_coverage:
  - 0.2602
  - 0.2514
  - 0.269
  b_coverage:
  - 0.2531
  - 0.2464
  - 0.2599
  difference:
    mean: 0.0071
    ci_lo: -0.0026
    ci_hi: 0.0167
    wilcoxon_p: 0.1701
    above: 23
    n: 40
- n_uavs: 24
  a_coverage:
  - 0.5062
  - 0.4922
  - 0.5203
  b_coverage:
  - 0.5017
  - 0.4864
  - 0.517
  difference:
    mean: 0.0046
    ci_lo: -0.0054
    ci_hi: 0.0145
    wilcoxon_p: 0.3011
    above: 23
    n: 40
