run: runs/exit/dual-uniform-adv-hint-kl05-f16-m64-s13
model_file: model.zip
other: policies/dual_exit-paper-uniform-U12-k1.zip
seeds: 9360-9439
n_uavs: 12
student:
  mean: 0.434
  ci95:
  - 0.429
  - 0.4391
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
student_vs_epg: 1.033
other_vs_epg: 1.037
student_minus_epg:
  mean: 0.014
  ci95:
  - 0.0068
  - 0.0212
  wilcoxon_p: 0.0003
  fields_above: 57
student_minus_other:
  mean: -0.0014
  ci95:
  - -0.0063
  - 0.0036
  wilcoxon_p: 0.5127
  fields_above: 38
other_minus_epg:
  mean: 0.0154
  ci95:
  - 0.0082
  - 0.0225
  wilcoxon_p: 0.0001
  fields_above: 59
wall_s: 764.5
