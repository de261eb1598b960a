seeds:
- 10000
- 10001
- 10002
- 10003
- 10004
model_stochastic:
  coverage_mean: 0.237398
  coverage_std: 0.0237113781969754
  coverage:
  - 0.2506
  - 0.26562
  - 0.25138
  - 0.21711
  - 0.20228
  residual_energy_mean: 0.44822025000000065
model_deterministic:
  coverage_mean: 0.158382
  coverage_std: 0.022496741452930465
  coverage:
  - 0.15286
  - 0.18906
  - 0.1707
  - 0.12087
  - 0.15842
  residual_energy_mean: 0.25079133333333326
random:
  coverage_mean: 0.0036119999999999998
  coverage_std: 0.00036847795049364893
  coverage:
  - 0.00319
  - 0.0032
  - 0.00393
  - 0.00409
  - 0.00365
  residual_energy_mean: 0.14203583333333328
always_serve:
  coverage_mean: 0.11640000000000002
  coverage_std: 0.01141227409414969
  coverage:
  - 0.104
  - 0.114
  - 0.114
  - 0.138
  - 0.112
  residual_energy_mean: 0.0995
