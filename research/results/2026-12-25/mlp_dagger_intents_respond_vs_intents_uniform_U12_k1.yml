a: runs/research/shipped/mlp_dagger_intents_respond-paper-uniform-U12-k1.zip
b: runs/research/shipped/mlp_dagger_intents-paper-uniform-U12-k1.zip
seeds: 9000-9039
n_uavs: 12
a_coverage:
- 0.3834
- 0.3735
- 0.3933
b_coverage:
- 0.3818
- 0.3731
- 0.3905
difference:
  mean: 0.0016
  ci_lo: -0.0087
  ci_hi: 0.012
  wilcoxon_p: 0.5717
  above: 20
  n: 40
