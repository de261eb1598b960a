import sys, numpy as np, torch as th
th.set_num_threads(1)
from gymnasium import spaces
import uavsb3
from uavsb3.core.sim import UAVSim
from uavsb3.policies import DualEnergyCnnLstmPolicy
from uavsb3.schedulers.policy import PolicyScheduler
from uavsb3.schedulers import make_scheduler
from uavsb3.warm_start import tell_teacher
cfg = uavsb3.ScenarioConfig.preset("paper-uniform", n_uavs=12, charge_kj=1.0, obs_own_action=True)
pol = DualEnergyCnnLstmPolicy(spaces.Box(0.0, 1.0, (7, 9, 9), np.float32), spaces.Discrete(11), lambda _: 1e-3, features_extractor_kwargs=dict(branch_inputs="all", battery_encoding="thermometer"))
pol.load_state_dict(th.load(sys.argv[1]))
sim = UAVSim(cfg, 1); sim.reset(seeds=[2001])
s = PolicyScheduler(pol, deterministic=True); s.reset(1, seeds=[2001]); te = make_scheduler("epg"); te.reset(1, seeds=[2001], config=cfg)
hist = {u: [] for u in range(12)}
for t in range(600):
    obs = sim.observe(); a = s.act(obs, sim); lab = te.act(obs, sim); tell_teacher(te, a)
    for u in range(12):
        hist[u].append((t, int(sim.battery[0, u]), int(sim.cell[0, u]), int(a[0, u]), int(lab[0, u])))
    sim.step(a)
print("stations", np.flatnonzero(sim.slots[0]))
for u in range(4):
    rows = [h for h in hist[u] if h[1] < 25 or h[3] != h[4]]
    print(u, rows[:25])
