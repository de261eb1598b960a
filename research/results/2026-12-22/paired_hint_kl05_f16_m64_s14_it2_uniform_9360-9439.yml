run: runs/exit/dual-uniform-adv-hint-kl05-f16-m64-s14
model_file: model.zip
other: policies/dual_exit-paper-uniform-U12-k1.zip
seeds: 9360-9439
n_uavs: 12
student:
  mean: 0.436
  ci95:
  - 0.4307
  - 0.4412
other_coverage:
  mean: 0.4354
  ci95:
  - 0.4309
  - 0.4399
epg:
  mean: 0.42
  ci95:
  - 0.4152
  - 0.4249
student_vs_epg: 1.038
other_vs_epg: 1.037
student_minus_epg:
  mean: 0.0159
  ci95:
  - 0.0091
  - 0.0228
  wilcoxon_p: 0.0
  fields_above: 53
student_minus_other:
  mean: 0.0006
  ci95:
  - -0.0045
  - 0.0057
  wilcoxon_p: 0.7083
  fields_above: 42
other_minus_epg:
  mean: 0.0154
  ci95:
  - 0.0082
  - 0.0225
  wilcoxon_p: 0.0001
  fields_above: 59
wall_s: 764.2
