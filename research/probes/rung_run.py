import sys, time, json, argparse, numpy as np, torch as th
th.set_num_threads(1)
import uavsb3
from uavsb3 import RewardConfig, make_vec_env, A2CLSTM, ScenarioConfig
from uavsb3.schedulers.policy import PolicyScheduler
from uavsb3.schedulers import make_scheduler
ap = argparse.ArgumentParser()
ap.add_argument("rung"); ap.add_argument("--steps", type=float, default=3e5); ap.add_argument("--lam", type=float, default=2000)
ap.add_argument("--lr", type=float, default=3e-4); ap.add_argument("--ent", type=float, default=0.01); ap.add_argument("--gamma", type=float, default=0.99)
ap.add_argument("--n-envs", type=int, default=16); ap.add_argument("--sg", type=float, default=1.0); ap.add_argument("--bs", type=int, default=64); ap.add_argument("--nstep", type=int, default=10); ap.add_argument("--gs", type=int, default=-1)
a = ap.parse_args()
ap2 = 1.0
rw = RewardConfig(energy_potential=a.lam, shaping_gamma=a.sg)
base = dict(A3=dict(grid=(3, 3), n_uavs=1, uniform_demand=0, stations=[(1, 1, 1)], initial_battery=(0.02, 0.1), horizon=60, obs_own_action=True),
            A0=dict(grid=(5, 5), n_uavs=1, uniform_demand=0, stations=[(2, 2, 1)], initial_battery=(0.02, 0.1), horizon=60, obs_own_action=True),
            A=dict(grid=(5, 5), n_uavs=1, uniform_demand=1, stations=[(2, 2, 1)], initial_battery=(0.02, 0.1), horizon=60, obs_own_action=True),
            B=dict(grid=(6, 6), n_uavs=4, uniform_demand=1, n_stations=2, slots=(1, 2), battery_kj=40.0, initial_battery=(0.3, 1.0), horizon=200, obs_own_action=True),
            B2=dict(grid=(6, 6), n_uavs=4, uniform_demand=2, n_stations=2, slots=(2, 3), battery_kj=40.0, initial_battery=(0.3, 1.0), horizon=200, obs_own_action=True))[a.rung]
cfg = ScenarioConfig(**base, rewards=rw); evcfg = ScenarioConfig(**base)
venv = make_vec_env(cfg, n_envs=a.n_envs, seed=5)
pk = dict(features_extractor_kwargs=dict(branch_inputs="all", battery_encoding="thermometer"), lstm_hidden_size=32, branch_features_dim=32, conv_channels=(8, 16))
model = A2CLSTM("DualEnergyCnnLstmPolicy", venv, learning_rate=a.lr, critic_learning_rate=2 * a.lr, buffer_size=800, batch_size=a.bs,
                learning_starts=5000, gradient_steps=a.gs, gamma=a.gamma, n_step=a.nstep, ent_coef=a.ent, reward_scale=0.02, policy_kwargs=pk, seed=0)
t0 = time.time(); model.learn(int(a.steps))
el = time.time() - t0
seeds = list(range(3000, 3032))
for det in [False]:
    r = uavsb3.evaluate(PolicyScheduler(model.policy, deterministic=det), evcfg, seeds=seeds)
    s = r.summary()
    charged = np.mean([rec.metrics["share_charge"] > 0 for rec in r.records])
    print(a.rung, vars(a), f"wall {el:.0f}s fps {a.steps/el:.0f} det={det}", {k: round(float(s[k]["mean"]), 3) for k in ["coverage_ratio", "share_charge", "share_fly", "share_serve", "share_rest"]}, "episodes charged", charged, flush=True)
