run: runs/s11/kl1m16_it3
model_file: latest.zip
other: policies/dual_exit-paper-uniform-U12-k1.zip
seeds: 9120-9199
student:
  mean: 0.4261
  ci95:
  - 0.421
  - 0.4312
other_coverage:
  mean: 0.4228
  ci95:
  - 0.4189
  - 0.4268
epg:
  mean: 0.423
  ci95:
  - 0.4178
  - 0.4282
student_vs_epg: 1.007
other_vs_epg: 1.0
student_minus_epg:
  mean: 0.0031
  ci95:
  - -0.0041
  - 0.0103
  wilcoxon_p: 0.5204
  fields_above: 42
student_minus_other:
  mean: 0.0033
  ci95:
  - -0.0029
  - 0.0094
  wilcoxon_p: 0.3596
  fields_above: 40
other_minus_epg:
  mean: -0.0001
  ci95:
  - -0.0067
  - 0.0065
  wilcoxon_p: 0.8856
  fields_above: 40
wall_s: 581.3
