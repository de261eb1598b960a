reward: team
critic_warmup: 1000000
timesteps: 3000000
n_envs: 16
hyperparams:
  n_steps: 250
  batch_size: 8192
  n_epochs: 2
  learning_rate: 3.0e-05
  gamma: 0.999
  gae_lambda: 0.95
  clip_range: 0.1
  ent_coef: 0.0
  demo_coef: 1.0
  demo_decay: 0.99
demonstrations: 1296000
monitor_seeds:
- 500
- 501
- 502
- 503
clone_coverage: 0.393435
monitor:
- timesteps: 0
  coverage: 0.393435
- timesteps: 1008192
  coverage: 0.393435
- timesteps: 1508352
  coverage: 0.39383750000000006
- timesteps: 2008512
  coverage: 0.39438249999999997
- timesteps: 2508672
  coverage: 0.37670750000000003
- timesteps: 3008832
  coverage: 0.39095
- timesteps: 3508992
  coverage: 0.37701250000000003
- timesteps: 4009152
  coverage: 0.401465
- timesteps: 4032000
  coverage: 0.387185
best_monitor_coverage: 0.401465
warmup_wall_s: 152.5
finetune_wall_s: 633.4
