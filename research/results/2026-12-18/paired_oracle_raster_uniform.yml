a: policies/compared/mlp_dagger-oracle-raster-paper-uniform-U12-k1.zip
b: policies/compared/mlp_dagger-raster-paper-uniform-U12-k1.zip
seeds: 9000-9039
a_coverage:
- 0.3811
- 0.3747
- 0.3875
b_coverage:
- 0.3919
- 0.385
- 0.3989
difference:
  mean: -0.0108
  ci_lo: -0.0178
  ci_hi: -0.0039
  wilcoxon_p: 0.0032
  above: 10
  n: 40
