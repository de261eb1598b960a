run: runs/exit/dual-uniform-adv-hint-kl05-m16-s9
model_file: model.zip
other: policies/dual_exit-paper-uniform-U12-k1.zip
seeds: 9280-9359
student:
  mean: 0.4253
  ci95:
  - 0.4197
  - 0.4309
other_coverage:
  mean: 0.4324
  ci95:
  - 0.4273
  - 0.4376
epg:
  mean: 0.4199
  ci95:
  - 0.4146
  - 0.4251
student_vs_epg: 1.013
other_vs_epg: 1.03
student_minus_epg:
  mean: 0.0055
  ci95:
  - -0.003
  - 0.0139
  wilcoxon_p: 0.0904
  fields_above: 49
student_minus_other:
  mean: -0.0071
  ci95:
  - -0.0138
  - -0.0004
  wilcoxon_p: 0.0669
  fields_above: 31
other_minus_epg:
  mean: 0.0126
  ci95:
  - 0.0044
  - 0.0208
  wilcoxon_p: 0.0026
  fields_above: 51
wall_s: 94.6
