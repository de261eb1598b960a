wall_s: 2144.0
num_timesteps: 1904640
uav_steps_per_s: 888.3
n_updates: 491
finished: '2026-12-15T07:18:50'
