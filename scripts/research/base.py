import sys, json, numpy as np, torch as th
th.set_num_threads(1)
import uavsb3
from uavsb3.schedulers import make_scheduler
preset = sys.argv[1]; seeds = eval(sys.argv[2])
cfg = uavsb3.ScenarioConfig.preset(preset, n_uavs=12, charge_kj=1.0)
for name in ["epg", "greedy", "serve"]:
    try:
        r = uavsb3.evaluate(make_scheduler(name), cfg, seeds=seeds)
    except Exception as e:
        print(name, e); continue
    s = r.summary()
    print(preset, name, {m: round(float(s[m]["mean"]), 4) for m in ["coverage_ratio", "share_serve", "share_charge", "share_fly", "share_rest", "residual_energy_ratio"]}, flush=True)
