a: runs/wideview/ship/mlp_dagger-wide212-paper-uniform-U12-k1.zip
b: policies/mlp_dagger-paper-uniform-U12-k1.zip
seeds: 9000-9039
a_coverage:
- 0.3878
- 0.3823
- 0.3932
b_coverage:
- 0.3897
- 0.3815
- 0.3979
difference:
  mean: -0.002
  ci_lo: -0.0093
  ci_hi: 0.0054
  wilcoxon_p: 0.5448
  above: 18
  n: 40
