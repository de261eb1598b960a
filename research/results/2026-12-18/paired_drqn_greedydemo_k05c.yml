a: runs/ship_dqfd_k05c_greedy_s200001/drqn-paper-clustered-U12-k0.5.zip
b: /tmp/drqn_old_k05c.zip
seeds: 9000-9039
a_coverage:
- 0.1032
- 0.0944
- 0.112
b_coverage:
- 0.0533
- 0.0478
- 0.0589
difference:
  mean: 0.0498
  ci_lo: 0.0426
  ci_hi: 0.057
  wilcoxon_p: 0.0
  above: 39
  n: 40
