run: runs/exit/dual-uniform-adv-hint-kl05-m16
model_file: model.zip
other: policies/dual_exit-paper-uniform-U12-k1.zip
seeds: 9000-9039
student:
  mean: 0.4255
  ci95:
  - 0.4182
  - 0.4327
other_coverage:
  mean: 0.4251
  ci95:
  - 0.418
  - 0.4322
epg:
  mean: 0.4161
  ci95:
  - 0.4081
  - 0.4242
student_vs_epg: 1.022
other_vs_epg: 1.021
student_minus_epg:
  mean: 0.0093
  ci95:
  - -0.0033
  - 0.0219
  wilcoxon_p: 0.1831
  fields_above: 23
student_minus_other:
  mean: 0.0004
  ci95:
  - -0.0077
  - 0.0085
  wilcoxon_p: 0.9417
  fields_above: 18
other_minus_epg:
  mean: 0.0089
  ci95:
  - -0.0015
  - 0.0193
  wilcoxon_p: 0.0548
  fields_above: 26
wall_s: 195.2
