import numpy as np, uavsb3, torch as th
from uavsb3 import ScenarioConfig, make_vec_env, A2CLSTM, RewardConfig
from uavsb3.schedulers import make_scheduler
A0 = ScenarioConfig(grid=(5, 5), n_uavs=1, uniform_demand=0, stations=[(2, 2, 1)], initial_battery=(0.02, 0.1), horizon=60, obs_own_action=True)
r = uavsb3.evaluate(make_scheduler("random"), A0, seeds=list(range(32)))
print("random", {k: round(float(v["mean"]), 3) for k, v in r.summary().items() if k.startswith("share")})
venv = make_vec_env(A0, n_envs=8, seed=1)
obs = venv.reset(); tot = np.zeros(8); ch = 0
for t in range(60):
    m = np.stack(venv.env_method("action_masks"))
    a = np.array([np.random.choice(np.flatnonzero(row)) for row in m])
    obs, rew, done, info = venv.step(a); tot += rew; ch += (a == 2).sum()
print("masked random returns", tot.round(2), "charge actions", ch)
