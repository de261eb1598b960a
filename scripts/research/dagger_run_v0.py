import time, sys, json, numpy as np, torch as th
th.set_num_threads(1)
from gymnasium import spaces
import uavsb3
from uavsb3.policies import DualEnergyCnnLstmPolicy
from uavsb3.warm_start import DaggerSettings, dagger
from uavsb3.schedulers.policy import PolicyScheduler
tag, teacher, preset = sys.argv[1], sys.argv[2], sys.argv[3]
rounds = int(sys.argv[4]) if len(sys.argv) > 4 else 4
cfg = uavsb3.ScenarioConfig.preset(preset, n_uavs=12, charge_kj=1.0)
obs_space = spaces.Box(0.0, 1.0, (4, 9, 9), np.float32)
th.manual_seed(0)
BI = sys.argv[5] if len(sys.argv) > 5 else "all"
pol = DualEnergyCnnLstmPolicy(obs_space, spaces.Discrete(11), lambda _: 1e-3, features_extractor_kwargs=dict(branch_inputs=BI))
VAL = list(range(2000, 2008))
log = open(f"results/research/{tag}.log", "a")
def p(s): print(s, flush=True); log.write(s + "\n"); log.flush()
k = [0]
def ev(policy):
    r = uavsb3.evaluate(PolicyScheduler(policy, deterministic=False), cfg, seeds=VAL)
    th.save(policy.state_dict(), f"results/research/{tag}_r{k[0]}.pt"); k[0] += 1
    s = r.summary()
    p("EVAL " + json.dumps({m: round(float(s[m]["mean"]), 4) for m in ["coverage_ratio", "share_serve", "share_charge", "share_fly", "share_rest", "charge_fail_count"]}))
    return s["coverage_ratio"]["mean"]
hist = dagger(pol, cfg, teacher, DaggerSettings(rounds=rounds), evaluate_fn=ev, log=p)
p("HIST " + json.dumps(hist))
