a: runs/u40/ship/mlp_dagger-neigh-paper-uniform-U40-k1.zip
b: runs/u40/ship/mlp_dagger-paper-uniform-U40-k1.zip
seeds: 9000-9039
a_coverage:
- 0.9233
- 0.9082
- 0.9384
b_coverage:
- 0.925
- 0.9135
- 0.9365
difference:
  mean: -0.0017
  ci_lo: -0.0117
  ci_hi: 0.0082
  wilcoxon_p: 0.7852
  above: 22
  n: 40
