run: runs/s10/kl1_it3
model_file: latest.zip
other: policies/dual_exit-paper-uniform-U12-k1.zip
seeds: 9000-9039
student:
  mean: 0.4268
  ci95:
  - 0.4199
  - 0.4337
other_coverage:
  mean: 0.4211
  ci95:
  - 0.4126
  - 0.4295
epg:
  mean: 0.4161
  ci95:
  - 0.4081
  - 0.4242
student_vs_epg: 1.026
other_vs_epg: 1.012
student_minus_epg:
  mean: 0.0106
  ci95:
  - -0.0005
  - 0.0218
  wilcoxon_p: 0.0584
  fields_above: 28
student_minus_other:
  mean: 0.0057
  ci95:
  - -0.0035
  - 0.0149
  wilcoxon_p: 0.2369
  fields_above: 25
other_minus_epg:
  mean: 0.0049
  ci95:
  - -0.0057
  - 0.0156
  wilcoxon_p: 0.1618
  fields_above: 26
wall_s: 309.8
