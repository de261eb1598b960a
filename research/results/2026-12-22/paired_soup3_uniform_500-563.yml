run: runs/soup/card-s13-s14
model_file: model.zip
other: policies/dual_exit-paper-uniform-U12-k1.zip
seeds: 500-563
n_uavs: 12
student:
  mean: 0.4314
  ci95:
  - 0.4256
  - 0.4372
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
student_vs_epg: 1.018
other_vs_epg: 1.012
student_minus_epg:
  mean: 0.0078
  ci95:
  - -0.0005
  - 0.0161
  wilcoxon_p: 0.0742
  fields_above: 40
student_minus_other:
  mean: 0.0028
  ci95:
  - -0.0036
  - 0.0093
  wilcoxon_p: 0.2015
  fields_above: 38
other_minus_epg:
  mean: 0.005
  ci95:
  - -0.0034
  - 0.0133
  wilcoxon_p: 0.2876
  fields_above: 35
wall_s: 188.6
