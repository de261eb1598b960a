import time, sys, json, argparse, numpy as np, torch as th
th.set_num_threads(1)
from gymnasium import spaces
import uavsb3
from uavsb3.policies import DualEnergyCnnLstmPolicy
from uavsb3.warm_start import DaggerSettings, dagger
from uavsb3.schedulers.policy import PolicyScheduler
ap = argparse.ArgumentParser()
ap.add_argument("tag"); ap.add_argument("--teacher", default="epg"); ap.add_argument("--preset", default="paper-uniform")
ap.add_argument("--rounds", type=int, default=4); ap.add_argument("--inputs", default="all"); ap.add_argument("--battery", default="thermometer")
ap.add_argument("--own", type=int, default=1); ap.add_argument("--cw", type=float, default=0.0); ap.add_argument("--sw", type=float, default=20.0); ap.add_argument("--n-envs", type=int, default=24)
ap.add_argument("--epochs-first", type=int, default=3); ap.add_argument("--epochs", type=int, default=2); ap.add_argument("--bc", type=int, default=48); ap.add_argument("--chunk", type=int, default=50); ap.add_argument("--burn", type=int, default=10); ap.add_argument("--lr", type=float, default=1e-3); ap.add_argument("--beta", type=float, default=0.5)
a = ap.parse_args()
cfg = uavsb3.ScenarioConfig.preset(a.preset, n_uavs=12, charge_kj=1.0, obs_own_action=bool(a.own))
C = cfg and (7 if a.own else 4)
obs_space = spaces.Box(0.0, 1.0, (C, 9, 9), np.float32)
th.manual_seed(0)
pol = DualEnergyCnnLstmPolicy(obs_space, spaces.Discrete(11), lambda _: 1e-3, features_extractor_kwargs=dict(branch_inputs=a.inputs, battery_encoding=a.battery))
VAL = list(range(2000, 2008))
log = open(f"results/research/{a.tag}.log", "a")
def p(s): print(s, flush=True); log.write(s + "\n"); log.flush()
p("ARGS " + json.dumps(vars(a)))
k = [0]
def ev(policy):
    r = uavsb3.evaluate(PolicyScheduler(policy, deterministic=False), cfg, seeds=VAL)
    th.save(policy.state_dict(), f"results/research/{a.tag}_r{k[0]}.pt"); k[0] += 1
    s = r.summary()
    p("EVAL " + json.dumps({m: round(float(s[m]["mean"]), 4) for m in ["coverage_ratio", "share_serve", "share_charge", "share_fly", "share_rest", "charge_fail_count"]}))
    return s["coverage_ratio"]["mean"]
hist = dagger(pol, cfg, a.teacher, DaggerSettings(rounds=a.rounds, n_envs=a.n_envs, epochs_first=a.epochs_first, epochs=a.epochs, class_weight_power=a.cw, switch_weight=a.sw, batch_chunks=a.bc, chunk=a.chunk, burn_in=a.burn, learning_rate=a.lr, beta_decay=a.beta), evaluate_fn=ev, log=p)
p("HIST " + json.dumps(hist))
