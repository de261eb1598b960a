run: runs/s11/kl1m16_it3
model_file: latest.zip
other: policies/dual_exit-paper-uniform-U12-k1.zip
seeds: 9000-9039
student:
  mean: 0.4251
  ci95:
  - 0.418
  - 0.4322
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
student_vs_epg: 1.021
other_vs_epg: 1.012
student_minus_epg:
  mean: 0.0089
  ci95:
  - -0.0015
  - 0.0193
  wilcoxon_p: 0.0548
  fields_above: 26
student_minus_other:
  mean: 0.004
  ci95:
  - -0.0046
  - 0.0126
  wilcoxon_p: 0.4721
  fields_above: 22
other_minus_epg:
  mean: 0.0049
  ci95:
  - -0.0057
  - 0.0156
  wilcoxon_p: 0.1618
  fields_above: 26
wall_s: 379.4
