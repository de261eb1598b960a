a: policies/compared/dual_exit-neigh-paper-uniform-U12-k1.zip
b: policies/dual_exit-paper-uniform-U12-k1.zip
seeds: 9000-9039
a_coverage:
- 0.4299
- 0.4207
- 0.4391
b_coverage:
- 0.4211
- 0.4126
- 0.4295
difference:
  mean: 0.0088
  ci_lo: -0.0027
  ci_hi: 0.0203
  wilcoxon_p: 0.0945
  above: 25
  n: 40
