clone: runs/research/dual_skip_distil_uniform
reward: team
timesteps: 150000
critic_warmup: 50000
learning_rate: 3.0e-05
ent_coef: 0.0
gradient_steps: 2
monitor_seeds:
- 500
- 501
- 502
- 503
- 504
- 505
- 506
- 507
monitor:
- timesteps: 0
  coverage: 0.3928175
- timesteps: 51840
  coverage: 0.3928175
- timesteps: 52032
  coverage: 0.3928175
- timesteps: 102144
  coverage: 0.3794725
- timesteps: 152256
  coverage: 0.37233625000000004
- timesteps: 202368
  coverage: 0.35506375
- timesteps: 203520
  coverage: 0.3658575
wall_s: 418.7
command:
- scripts/research/a2c_finetune_dual.py
- --clone
- runs/research/dual_skip_distil_uniform
- --timesteps
- '150000'
- --critic-warmup
- '50000'
- --gradient-steps
- '2'
- --monitor-every
- '50000'
- --monitor-seeds
- 500-507
- --out
- runs/research/a2c_ft_uniform
