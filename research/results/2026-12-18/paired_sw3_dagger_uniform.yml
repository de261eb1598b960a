a: runs/s9/ship/mlp_dagger-sw3-paper-uniform-U12-k1.zip
b: policies/mlp_dagger-paper-uniform-U12-k1.zip
seeds: 9000-9039
a_coverage:
- 0.3654
- 0.3569
- 0.3739
b_coverage:
- 0.3897
- 0.3815
- 0.3979
difference:
  mean: -0.0243
  ci_lo: -0.0334
  ci_hi: -0.0153
  wilcoxon_p: 0.0
  above: 7
  n: 40
