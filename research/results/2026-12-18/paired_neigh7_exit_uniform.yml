a: runs/neigh7/ship/mlp_exit-neigh-paper-uniform-U12-k1.zip
b: policies/mlp_exit-paper-uniform-U12-k1.zip
seeds: 9000-9039
a_coverage:
- 0.4038
- 0.3909
- 0.4167
b_coverage:
- 0.4034
- 0.3966
- 0.4102
difference:
  mean: 0.0004
  ci_lo: -0.0125
  ci_hi: 0.0133
  wilcoxon_p: 0.3336
  above: 21
  n: 40
