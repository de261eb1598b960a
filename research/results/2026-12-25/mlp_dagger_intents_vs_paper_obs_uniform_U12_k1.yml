a: runs/research/shipped/mlp_dagger_intents-paper-uniform-U12-k1.zip
b: policies/mlp_dagger-paper-uniform-U12-k1.zip
seeds: 9000-9039
n_uavs: 12
a_coverage:
- 0.3818
- 0.3731
- 0.3905
b_coverage:
- 0.3914
- 0.3846
- 0.3981
difference:
  mean: -0.0096
  ci_lo: -0.0185
  ci_hi: -0.0007
  wilcoxon_p: 0.0381
  above: 15
  n: 40
