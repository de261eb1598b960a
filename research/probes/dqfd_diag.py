#!/usr/bin/env python
"""DQfD probe: pre-train a DRQN on EPG demonstrations with variants of the loss and
print, per block of gradient steps, the greedy policy's agreement with the teacher's actions on
the demonstrations by label class (REST / SERVE / CHARGE / FLY and the switches: a label that
differs from the UAV's previous one) and its coverage on monitor seeds 500-507.

    python research/probes/dqfd_diag.py --variant base --fields 8 --steps 1500 --every 500
"""

from __future__ import annotations

import argparse
import time

import numpy as np
import torch as th

from uavsb3.core.config import ScenarioConfig
from uavsb3.envs.vec_env import make_vec_env
from uavsb3.training.dqfd import collect_demonstrations, demo_field_seeds, greedy_scores
from uavsb3.training.run import _flatten, apply_sets, build_model, load_hyperparams


def agreement(model, buf) -> dict[str, float]:
    slots = np.flatnonzero(buf.lengths > 0)
    T = int(buf.lengths[slots].max())
    q_net = model.policy.q_net
    preds = np.empty((len(slots), T), dtype=np.int64)
    with th.no_grad():
        for lo in range(0, len(slots), 256):
            idx = slots[lo:lo + 256]
            obs = th.as_tensor(buf.observations[idx, :T]).swapaxes(0, 1)
            q, _ = q_net(obs, model.policy.initial_state(len(idx)))
            masks = th.as_tensor(buf.action_masks[idx, :T]).swapaxes(0, 1)
            preds[lo:lo + len(idx)] = th.where(masks, q, -th.inf).argmax(-1).T.numpy()
    labels = buf.actions[slots, :T]
    prev = np.concatenate([np.zeros((len(slots), 1), np.int64), labels[:, :-1]], axis=1)
    out = {}
    for name, sel in (("rest", labels == 0), ("serve", labels == 1), ("charge", labels == 2),
                      ("fly", labels >= 3), ("switch", labels != prev), ("all", labels >= 0)):
        out[name] = f"{(preds[sel] == labels[sel]).mean():.3f}/{sel.mean():.3f}"
    return out


def main() -> None:
    p = argparse.ArgumentParser()
    p.add_argument("--variant", default="base")
    p.add_argument("--fields", type=int, default=8)
    p.add_argument("--steps", type=int, default=1500)
    p.add_argument("--every", type=int, default=500)
    p.add_argument("--set", nargs="*", default=[])
    args = p.parse_args()
    th.set_num_threads(1)
    hp = load_hyperparams("drqn", "dqfd", "uavsb3/hyperparams/drqn_recipe.yml", fallback=False)
    hp.pop("warm_start")
    hp["n_timesteps"] = 1
    config = ScenarioConfig.preset("paper-uniform", n_uavs=12, charge_kj=1.0)
    sc = config.to_dict()
    apply_sets(hp, sc, {f"scenario.{k}": v for k, v in _flatten(hp.pop("scenario"))})
    sets = {}
    for kv in args.set:
        k, v = kv.split("=", 1)
        import yaml
        sets[k] = yaml.safe_load(v)
    apply_sets(hp, sc, sets)
    config = ScenarioConfig.from_dict(sc)
    venv = make_vec_env(config, n_envs=16, seed=200000)
    model = build_model("drqn", venv, hp, seed=200000, tensorboard_log=None, verbose=0)
    td_weight = 0.0 if args.variant == "notd" else 1.0
    if td_weight != 1.0:
        orig = model.dqfd_loss

        def loss(batch, demo):
            total, parts, q_sa = orig(batch, demo)
            return total - (1 - td_weight) * parts["td"], parts, q_sa
        model.dqfd_loss = loss
    buf, score = collect_demonstrations(model, config, demo_field_seeds(1, args.fields))
    model.set_demonstrations(buf)
    print("teacher", score, flush=True)
    t0 = time.time()
    done = 0
    while done < args.steps:
        losses = model.pretrain(args.every)
        done += args.every
        model.refresh_demonstration_states()
        print(done, {k: round(v, 3) for k, v in losses.items()}, agreement(model, buf),
              greedy_scores(model, config, range(500, 508)), f"{time.time() - t0:.0f}s",
              flush=True)


if __name__ == "__main__":
    main()
