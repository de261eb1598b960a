import numpy as np, uavsb3
from uavsb3.core.sim import UAVSim
from uavsb3.schedulers import make_scheduler
cfg = uavsb3.ScenarioConfig.preset("paper-uniform", n_uavs=12, charge_kj=1.0)
sim = UAVSim(cfg, 1); sim.reset(seeds=[2000]); t = make_scheduler("epg"); t.reset(1, seeds=[2000], config=cfg)
A = []; B = []; ST = []
for s in range(1000):
    a = t.act(sim.observe(), sim); A.append(a[0].copy()); B.append(sim.battery[0].copy())
    ST.append(np.take_along_axis(sim.slots, sim.cell, 1)[0] > 0); sim.step(a)
A = np.array(A); B = np.array(B); ST = np.array(ST)
for u in range(3):
    runs = []; cur = A[0, u]; n = 0; b0 = B[0, u]
    for s in range(1000):
        if A[s, u] == cur: n += 1
        else: runs.append(f"{cur}x{n}@{int(b0)}{'S' if ST[s-1,u] else ''}"); cur = A[s, u]; n = 1; b0 = B[s, u]
    runs.append(f"{cur}x{n}@{int(b0)}")
    print(u, " ".join(runs[:40]), "... total runs", len(runs))
print("stations", np.flatnonzero(sim.slots[0]), sim.slots[0][sim.slots[0] > 0])
print("final cells", sim.cell[0])
