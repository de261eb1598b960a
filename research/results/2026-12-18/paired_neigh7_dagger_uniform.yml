a: runs/neigh7/ship/mlp_dagger-neigh-paper-uniform-U12-k1.zip
b: policies/mlp_dagger-paper-uniform-U12-k1.zip
seeds: 9000-9039
a_coverage:
- 0.3955
- 0.3885
- 0.4025
b_coverage:
- 0.3897
- 0.3815
- 0.3979
difference:
  mean: 0.0058
  ci_lo: -0.0023
  ci_hi: 0.0139
  wilcoxon_p: 0.2016
  above: 23
  n: 40
