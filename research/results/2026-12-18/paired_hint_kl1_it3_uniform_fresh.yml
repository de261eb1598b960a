run: runs/s10/kl1_it3
model_file: latest.zip
other: policies/dual_exit-paper-uniform-U12-k1.zip
seeds: 9040-9119
student:
  mean: 0.4181
  ci95:
  - 0.4126
  - 0.4236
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
student_vs_epg: 0.988
other_vs_epg: 0.994
student_minus_epg:
  mean: -0.0053
  ci95:
  - -0.0125
  - 0.002
  wilcoxon_p: 0.3399
  fields_above: 43
student_minus_other:
  mean: -0.0026
  ci95:
  - -0.0084
  - 0.0032
  wilcoxon_p: 0.5504
  fields_above: 41
other_minus_epg:
  mean: -0.0027
  ci95:
  - -0.0094
  - 0.004
  wilcoxon_p: 0.3596
  fields_above: 33
wall_s: 541.3
