run: runs/soup/card-s13-s14-f16
model_file: model.zip
other: policies/dual_exit-paper-uniform-U12-k1.zip
seeds: 9440-9519
n_uavs: 12
student:
  mean: 0.4301
  ci95:
  - 0.425
  - 0.4353
other_coverage:
  mean: 0.4311
  ci95:
  - 0.4261
  - 0.4361
epg:
  mean: 0.4208
  ci95:
  - 0.416
  - 0.4255
student_vs_epg: 1.022
other_vs_epg: 1.025
student_minus_epg:
  mean: 0.0094
  ci95:
  - 0.0022
  - 0.0166
  wilcoxon_p: 0.0092
  fields_above: 51
student_minus_other:
  mean: -0.001
  ci95:
  - -0.0062
  - 0.0043
  wilcoxon_p: 0.878
  fields_above: 39
other_minus_epg:
  mean: 0.0103
  ci95:
  - 0.0035
  - 0.0172
  wilcoxon_p: 0.0014
  fields_above: 54
wall_s: 265.1
