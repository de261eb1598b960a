wall_s: 2139.9
num_timesteps: 1904640
uav_steps_per_s: 890.0
n_updates: 491
finished: '2026-12-15T07:18:46'
