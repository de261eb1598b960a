run: runs/soup/card-s13-s14-f16
model_file: model.zip
other: policies/dual_exit-paper-uniform-U12-k1.zip
seeds: 500-563
n_uavs: 12
student:
  mean: 0.4336
  ci95:
  - 0.4284
  - 0.4388
other_coverage:
  mean: 0.4285
  ci95:
  - 0.4231
  - 0.4339
epg:
  mean: 0.4236
  ci95:
  - 0.4182
  - 0.429
student_vs_epg: 1.024
other_vs_epg: 1.012
student_minus_epg:
  mean: 0.01
  ci95:
  - 0.0019
  - 0.0181
  wilcoxon_p: 0.0218
  fields_above: 39
student_minus_other:
  mean: 0.0051
  ci95:
  - -0.0015
  - 0.0116
  wilcoxon_p: 0.0945
  fields_above: 40
other_minus_epg:
  mean: 0.005
  ci95:
  - -0.0034
  - 0.0133
  wilcoxon_p: 0.2876
  fields_above: 35
wall_s: 80.4
