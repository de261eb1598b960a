a: runs/research/shipped/mlp_dagger_intents_respond-paper-uniform-U12-k1.zip
b: policies/mlp_dagger-paper-uniform-U12-k1.zip
seeds: 9000-9039
n_uavs: 12
a_coverage:
- 0.3834
- 0.3735
- 0.3933
b_coverage:
- 0.3914
- 0.3846
- 0.3981
difference:
  mean: -0.008
  ci_lo: -0.019
  ci_hi: 0.003
  wilcoxon_p: 0.2064
  above: 17
  n: 40
