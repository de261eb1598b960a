"""Probe: A2C-LSTM (the paper's algorithm) started from a distilled dual CNN-LSTM clone.

The clone's weights go into a fresh ``A2CLSTM`` with the recipe's replay settings, the
critic is fitted first with every actor parameter frozen (``critic_only``), then the actor
moves; the sampling policy is measured on the monitor seeds every ``--monitor-every``
UAV-steps (``MonitorCallback``: TensorBoard ``eval/coverage_ratio``, ``best_model.zip``) and a
``finetune.yml`` records the curve. The clone's observation options are kept; the reward is
the team term of ``uavsb3.training.imitation.FINETUNE_REWARDS`` (or the paper's).

    python research/probes/a2c_finetune_dual.py --clone runs/research/dual_skip_distil_uniform \\
        --timesteps 300000 --critic-warmup 100000 --out runs/research/a2c_ft_uniform
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import torch as th
import yaml

from uavsb3.algorithms.a2c_lstm import A2CLSTM
from uavsb3.core.config import RewardConfig, ScenarioConfig
from uavsb3.core.io import atomic_write_yaml
from uavsb3.envs.vec_env import make_vec_env
from uavsb3.evaluation import parse_seeds
from uavsb3.policies.dual_energy import DualEnergyCnnLstmPolicy
from uavsb3.training.imitation import FINETUNE_REWARDS, MonitorCallback
from uavsb3.training.warm_start import critic_only


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--clone", type=Path, required=True, help="run folder of scripts/imitate.py")
    p.add_argument("--timesteps", type=int, default=300_000)
    p.add_argument("--critic-warmup", type=int, default=100_000)
    p.add_argument("--reward", choices=sorted(FINETUNE_REWARDS), default="team")
    p.add_argument("--learning-rate", type=float, default=3e-5)
    p.add_argument("--ent-coef", type=float, default=0.0)
    p.add_argument("--n-envs", type=int, default=16)
    p.add_argument("--gradient-steps", type=int, default=2,
                   help="updates per train_freq = 10 slots of every env (-1: one per slot)")
    p.add_argument("--monitor-seeds", default="500-507")
    p.add_argument("--monitor-every", type=int, default=100_000)
    p.add_argument("--out", type=Path, required=True)
    args = p.parse_args(argv)
    th.set_num_threads(1)
    record = yaml.safe_load((args.clone / "config.yml").read_text())
    config = ScenarioConfig.from_dict(record["scenario"])
    train_cfg = config.replace(rewards=RewardConfig(**FINETUNE_REWARDS[args.reward]))
    clone = A2CLSTM.load(args.clone / "model.zip", device="cpu")
    model = A2CLSTM(DualEnergyCnnLstmPolicy, make_vec_env(train_cfg, n_envs=args.n_envs, seed=0),
                    policy_kwargs=clone.policy_kwargs, learning_rate=args.learning_rate,
                    critic_learning_rate=1e-3, buffer_size=768, batch_size=96,
                    segment_length=45, burn_in=5, gamma=0.999, n_step=10,
                    ent_coef=args.ent_coef, reward_scale=1.0, learning_starts=10_000,
                    train_freq=10, gradient_steps=args.gradient_steps, max_grad_norm=0.5,
                    seed=0,
                    tensorboard_log=str(args.out / "tb"))
    model.policy.load_state_dict(clone.policy.state_dict())
    model.policy_target.load_state_dict(clone.policy.state_dict())
    seeds = parse_seeds(args.monitor_seeds)
    args.out.mkdir(parents=True, exist_ok=True)
    monitor = MonitorCallback(config, seeds, args.monitor_every, args.out / "best_model.zip",
                              log=lambda line: print(line, flush=True))
    monitor.init_callback(model)
    monitor.measure()
    t0 = time.perf_counter()
    with critic_only(model.policy):
        model.learn(args.critic_warmup, tb_log_name="critic_warmup")
    print(f"critic warm-up {args.critic_warmup} UAV-steps ({time.perf_counter() - t0:.0f} s)",
          flush=True)
    monitor.measure()
    model.learn(args.timesteps, callback=monitor, tb_log_name="a2c", reset_num_timesteps=False)
    monitor.measure()
    atomic_write_yaml(args.out / "finetune.yml", {
        "clone": str(args.clone), "reward": args.reward, "timesteps": args.timesteps,
        "critic_warmup": args.critic_warmup, "learning_rate": args.learning_rate,
        "ent_coef": args.ent_coef, "gradient_steps": args.gradient_steps,
        "monitor_seeds": seeds, "monitor": monitor.history,
        "wall_s": round(time.perf_counter() - t0, 1), "command": sys.argv})
    return 0


if __name__ == "__main__":
    sys.exit(main())
