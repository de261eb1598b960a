wall_s: 313.9
num_timesteps: 1501440
uav_steps_per_s: 4783.1
n_updates: 772
finished: '2026-12-15T06:53:09'
