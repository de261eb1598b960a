run: runs/exit/dual-uniform-adv-hint-kl05-m16
model_file: model.zip
other: policies/dual_exit-paper-uniform-U12-k1.zip
seeds: 9040-9119
student:
  mean: 0.4334
  ci95:
  - 0.4285
  - 0.4384
other_coverage:
  mean: 0.4272
  ci95:
  - 0.4219
  - 0.4325
epg:
  mean: 0.4234
  ci95:
  - 0.4178
  - 0.429
student_vs_epg: 1.024
other_vs_epg: 1.009
student_minus_epg:
  mean: 0.01
  ci95:
  - 0.0026
  - 0.0174
  wilcoxon_p: 0.0024
  fields_above: 49
student_minus_other:
  mean: 0.0062
  ci95:
  - 0.0
  - 0.0124
  wilcoxon_p: 0.0284
  fields_above: 49
other_minus_epg:
  mean: 0.0038
  ci95:
  - -0.0032
  - 0.0107
  wilcoxon_p: 0.2324
  fields_above: 44
wall_s: 311.8
