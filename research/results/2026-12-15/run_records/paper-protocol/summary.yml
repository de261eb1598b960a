wall_s: 663.3
num_timesteps: 1200000
uav_steps_per_s: 1809.1
n_updates: 9960
finished: '2026-12-15T07:18:46'
