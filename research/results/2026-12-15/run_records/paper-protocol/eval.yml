seeds:
- 10000
- 10001
- 10002
- 10003
- 10004
- 10005
- 10006
- 10007
model_stochastic:
  coverage_mean: 0.11775
  coverage_std: 0.009666307464590605
  coverage:
  - 0.104
  - 0.114
  - 0.114
  - 0.138
  - 0.112
  - 0.126
  - 0.12
  - 0.114
  residual_energy_mean: 0.09962499999999988
model_deterministic:
  coverage_mean: 0.11775
  coverage_std: 0.009666307464590605
  coverage:
  - 0.104
  - 0.114
  - 0.114
  - 0.138
  - 0.112
  - 0.126
  - 0.12
  - 0.114
  residual_energy_mean: 0.09962499999999988
random:
  coverage_mean: 0.00372625
  coverage_std: 0.00040978462330839096
  coverage:
  - 0.00319
  - 0.0032
  - 0.00393
  - 0.00409
  - 0.00365
  - 0.00448
  - 0.00355
  - 0.00372
  residual_energy_mean: 0.14217838541666658
always_serve:
  coverage_mean: 0.11775
  coverage_std: 0.009666307464590605
  coverage:
  - 0.104
  - 0.114
  - 0.114
  - 0.138
  - 0.112
  - 0.126
  - 0.12
  - 0.114
  residual_energy_mean: 0.0995
