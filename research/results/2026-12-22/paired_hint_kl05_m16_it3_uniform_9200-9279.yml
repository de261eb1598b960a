run: runs/exit/dual-uniform-adv-hint-kl05-m16
model_file: model.zip
other: policies/dual_exit-paper-uniform-U12-k1.zip
seeds: 9200-9279
student:
  mean: 0.4348
  ci95:
  - 0.4305
  - 0.439
other_coverage:
  mean: 0.4259
  ci95:
  - 0.4214
  - 0.4303
epg:
  mean: 0.4209
  ci95:
  - 0.4155
  - 0.4263
student_vs_epg: 1.033
other_vs_epg: 1.012
student_minus_epg:
  mean: 0.0139
  ci95:
  - 0.0073
  - 0.0204
  wilcoxon_p: 0.0003
  fields_above: 53
student_minus_other:
  mean: 0.0089
  ci95:
  - 0.0037
  - 0.0141
  wilcoxon_p: 0.0027
  fields_above: 52
other_minus_epg:
  mean: 0.0049
  ci95:
  - -0.0022
  - 0.0121
  wilcoxon_p: 0.1461
  fields_above: 46
wall_s: 292.6
