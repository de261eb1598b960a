run: runs/s11/kl1m16_it3
model_file: latest.zip
other: policies/dual_exit-paper-uniform-U12-k1.zip
seeds: 9040-9119
student:
  mean: 0.4272
  ci95:
  - 0.4219
  - 0.4325
other_coverage:
  mean: 0.4207
  ci95:
  - 0.417
  - 0.4245
epg:
  mean: 0.4234
  ci95:
  - 0.4178
  - 0.429
student_vs_epg: 1.009
other_vs_epg: 0.994
student_minus_epg:
  mean: 0.0038
  ci95:
  - -0.0032
  - 0.0107
  wilcoxon_p: 0.2324
  fields_above: 44
student_minus_other:
  mean: 0.0065
  ci95:
  - 0.0007
  - 0.0123
  wilcoxon_p: 0.0187
  fields_above: 49
other_minus_epg:
  mean: -0.0027
  ci95:
  - -0.0094
  - 0.004
  wilcoxon_p: 0.3596
  fields_above: 33
wall_s: 665.3
