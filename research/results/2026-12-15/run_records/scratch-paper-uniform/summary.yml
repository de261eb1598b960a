wall_s: 539.6
num_timesteps: 3002880
uav_steps_per_s: 5565.2
n_updates: 777
finished: '2026-12-15T06:52:42'
