a: policies/dual_exit-paper-clustered-U4-40-k1.zip
b: /tmp/old_cards/dual_exit-paper-clustered-U4-40-k1-it3.zip
seeds: 9000-9039
a_coverage:
- 0.2386
- 0.2203
- 0.2569
b_coverage:
- 0.2323
- 0.2155
- 0.2492
difference:
  mean: 0.0063
  ci_lo: -0.0001
  ci_hi: 0.0127
  wilcoxon_p: 0.1
  above: 24
  n: 40
