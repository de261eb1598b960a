a: policies/dual_exit-paper-clustered-U4-40-k0.5.zip
b: /tmp/old_cards/dual_exit-paper-clustered-U4-40-k0.5-it3.zip
seeds: 9000-9039
a_coverage:
- 0.1564
- 0.145
- 0.1678
b_coverage:
- 0.1516
- 0.1422
- 0.1609
difference:
  mean: 0.0049
  ci_lo: -0.0017
  ci_hi: 0.0114
  wilcoxon_p: 0.2163
  above: 24
  n: 40
