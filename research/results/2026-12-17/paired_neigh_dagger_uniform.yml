a: policies/compared/mlp_dagger-neigh-paper-uniform-U12-k1.zip
b: policies/mlp_dagger-paper-uniform-U12-k1.zip
seeds: 9000-9039
a_coverage:
- 0.3914
- 0.3846
- 0.3981
b_coverage:
- 0.3897
- 0.3815
- 0.3979
difference:
  mean: 0.0017
  ci_lo: -0.0062
  ci_hi: 0.0095
  wilcoxon_p: 0.6656
  above: 20
  n: 40
