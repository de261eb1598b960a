seeds:
- 10000
- 10001
- 10002
- 10003
- 10004
model_stochastic:
  coverage_mean: 0.118428
  coverage_std: 0.007289999725651576
  coverage:
  - 0.11087
  - 0.11797
  - 0.11159
  - 0.13092
  - 0.12079
  residual_energy_mean: 0.10285099999999998
model_deterministic:
  coverage_mean: 0.11640000000000002
  coverage_std: 0.01141227409414969
  coverage:
  - 0.104
  - 0.114
  - 0.114
  - 0.138
  - 0.112
  residual_energy_mean: 0.09959999999999991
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
