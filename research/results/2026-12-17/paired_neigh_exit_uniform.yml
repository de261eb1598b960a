a: policies/compared/mlp_exit-neigh-paper-uniform-U12-k1.zip
b: policies/mlp_exit-paper-uniform-U12-k1.zip
seeds: 9000-9039
a_coverage:
- 0.4139
- 0.407
- 0.4208
b_coverage:
- 0.4034
- 0.3966
- 0.4102
difference:
  mean: 0.0105
  ci_lo: 0.0028
  ci_hi: 0.0182
  wilcoxon_p: 0.0102
  above: 26
  n: 40
