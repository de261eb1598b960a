run: runs/exit/dual-uniform-adv-hint-kl05-m16
model_file: model.zip
other: policies/dual_exit-paper-uniform-U12-k1.zip
seeds: 9120-9199
student:
  mean: 0.4309
  ci95:
  - 0.4265
  - 0.4353
other_coverage:
  mean: 0.4261
  ci95:
  - 0.421
  - 0.4312
epg:
  mean: 0.423
  ci95:
  - 0.4178
  - 0.4282
student_vs_epg: 1.019
other_vs_epg: 1.007
student_minus_epg:
  mean: 0.0079
  ci95:
  - 0.0015
  - 0.0144
  wilcoxon_p: 0.0144
  fields_above: 47
student_minus_other:
  mean: 0.0048
  ci95:
  - -0.0004
  - 0.01
  wilcoxon_p: 0.0479
  fields_above: 47
other_minus_epg:
  mean: 0.0031
  ci95:
  - -0.0041
  - 0.0103
  wilcoxon_p: 0.5204
  fields_above: 42
wall_s: 212.7
