run: runs/exit/dual-uniform-adv-hint-kl05-f16
model_file: it2.zip
other: policies/dual_exit-paper-uniform-U12-k1.zip
seeds: 9040-9119
n_uavs: 12
student:
  mean: 0.4273
  ci95:
  - 0.4218
  - 0.4328
other_coverage:
  mean: 0.4334
  ci95:
  - 0.4285
  - 0.4384
epg:
  mean: 0.4234
  ci95:
  - 0.4178
  - 0.429
student_vs_epg: 1.009
other_vs_epg: 1.024
student_minus_epg:
  mean: 0.0039
  ci95:
  - -0.0033
  - 0.011
  wilcoxon_p: 0.2268
  fields_above: 41
student_minus_other:
  mean: -0.0061
  ci95:
  - -0.0122
  - -0.0001
  wilcoxon_p: 0.0284
  fields_above: 31
other_minus_epg:
  mean: 0.01
  ci95:
  - 0.0026
  - 0.0174
  wilcoxon_p: 0.0024
  fields_above: 49
wall_s: 288.9
