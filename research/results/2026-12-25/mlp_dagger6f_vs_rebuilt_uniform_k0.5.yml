a: runs/research/shipped/mlp_dagger6f-paper-uniform-U4-40-k0.5.zip
b: policies/stages/paper-uniform-U4-40-k0.5/mlp_dagger-a6706e30b260/policy.zip
seeds: 9000-9039
by_n_uavs:
- n_uavs: 4
  a_coverage:
  - 0.0767
  - 0.0723
  - 0.081
  b_coverage:
  - 0.0801
  - 0.0749
  - 0.0853
  difference:
    mean: -0.0034
    ci_lo: -0.0096
    ci_hi: 0.0028
    wilcoxon_p: 0.4358
    above: 20
    n: 40
- n_uavs: 12
  a_coverage:
  - 0.2563
  - 0.2496
  - 0.263
  b_coverage:
  - 0.2519
  - 0.2457
  - 0.2581
  difference:
    mean: 0.0044
    ci_lo: -0.0028
    ci_hi: 0.0116
    wilcoxon_p: 0.4161
    above: 23
    n: 40
- n_uavs: 24
  a_coverage:
  - 0.4554
  - 0.4429
  - 0.4678
  b_coverage:
  - 0.4331
  - 0.4195
  - 0.4468
  difference:
    mean: 0.0223
    ci_lo: 0.0089
    ci_hi: 0.0357
    wilcoxon_p: 0.0017
    above: 30
    n: 40
- n_uavs: 40
  a_coverage:
  - 0.6661
  - 0.6467
  - 0.6855
  b_coverage:
  - 0.621
  - 0.603
  - 0.6389
  difference:
    mean: 0.0451
    ci_lo: 0.0268
    ci_hi: 0.0635
    wilcoxon_p: 0.0
    above: 34
    n: 40
