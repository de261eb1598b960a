"""How noisy is the rollout planner's choice? (the uniform 1.05 x goal)

The planner over a base policy runs its episodes as usual (one rollout a candidate). Every
``--every``-th slot its candidates of that slot are scored again with ``--repeats`` fresh
sets of common random numbers, the other UAVs' first actions unchanged. Printed per slot
group and in total:

- ``sd``: the standard deviation of one candidate's score across the repeats (the noise of a
  one-rollout score), against ``spread``: the standard deviation across a UAV's candidates of
  their mean scores (the signal);
- ``adv_sd`` against ``adv``: the same for a candidate's advantage (its score minus the mean
  of its UAV's candidates in the same repeat, what common random numbers make less noisy): its
  standard deviation across the repeats against the magnitude of its mean;
- ``agree_n``: how often the best candidate of the mean of ``n`` repeats is the best of the
  mean of the other repeats (a retest: 1 when the choice is noise-free), for n = 1, 2, 4.

Run: ``python research/probes/rollout_noise.py --base policies/dual_exit-paper-uniform-U12-k1.zip
--preset paper-uniform --seeds 760-761
--out research/results/2026-12-17/rollout_noise_dual_uniform.yml``
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
import torch as th

from uavsb3 import ScenarioConfig, load_policy
from uavsb3.core.io import atomic_write_yaml
from uavsb3.core.sim import UAVSim
from uavsb3.evaluation.runner import parse_seeds
from uavsb3.schedulers.rollout import RolloutScheduler, _draw, base_probabilities, battery_value_of
from uavsb3.training.imitation import student_config


def retest(scores: np.ndarray, pair: np.ndarray, n: int) -> float:
    """Share of UAVs whose best candidate by the mean of repeats ``[0, n)`` is also the best
    by the mean of repeats ``[n, 2n)`` (``scores``: ``(repeats, candidates)``)."""
    a, b = scores[:n].mean(0), scores[n:2 * n].mean(0)
    agree = []
    for q in np.unique(pair):
        here = pair == q
        agree.append(np.argmax(a[here]) == np.argmax(b[here]))
    return float(np.mean(agree))


def write_summary(args, argv, c, sd, spread, adv_sd, adv_mag, agree, t) -> dict:
    """The totals so far into ``args.out`` (rewritten at every probed slot)."""
    summary = {"slots_probed_to": t,
               "command": "python research/probes/rollout_noise.py " + " ".join(argv or []),
               "base": str(args.base), "preset": args.preset, "seeds": args.seeds,
               "battery_value": c, "repeats": args.repeats, "every": args.every,
               "candidates": len(sd), "score_sd_one_rollout": float(np.mean(sd)),
               "spread_of_candidate_means": float(np.mean(spread)),
               "advantage_sd_one_rollout": float(np.mean(adv_sd)),
               "advantage_of_the_mean_abs": float(np.mean(adv_mag)),
               "retest_agreement": {n: float(np.mean(v)) for n, v in agree.items() if v}}
    atomic_write_yaml(args.out, summary)
    return summary


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--base", type=Path, required=True)
    p.add_argument("--preset", default="paper-uniform")
    p.add_argument("--n-uavs", type=int, default=12)
    p.add_argument("--seeds", default="760-761")
    p.add_argument("--calib-seeds", default="700-701")
    p.add_argument("--every", type=int, default=25)
    p.add_argument("--repeats", type=int, default=8)
    p.add_argument("--out", type=Path, required=True)
    args = p.parse_args(argv)
    th.set_num_threads(1)
    seeds = parse_seeds(args.seeds)
    config = student_config(ScenarioConfig.preset(args.preset, n_uavs=args.n_uavs))
    base = load_policy(args.base, config, deterministic=False)
    c = battery_value_of(base, config, parse_seeds(args.calib_seeds))
    ro = RolloutScheduler(base, battery_value=c)
    rng = np.random.default_rng(11)
    sim = UAVSim(config, len(seeds))
    sim.reset(seeds=seeds)
    ro.reset(len(seeds), seeds=seeds, config=config)
    sd, spread, adv_sd, adv_mag, agree = [], [], [], [], {1: [], 2: [], 4: []}
    for t in range(config.horizon):
        obs = sim.observe()
        if t % args.every == 0 and config.horizon - t > ro.horizon:
            E, U = obs.shape[:2]
            p_ = base_probabilities(base.policy, obs, sim.action_masks())
            actions = _draw(p_, rng.random((E, U)))
            envs, uavs, acts = ro._candidates(p_)
            if envs.size:
                crn = rng.random((args.repeats, E, ro.horizon - 1, U))
                scores = np.stack([ro._score(sim, actions, envs, uavs, acts, crn[r:r + 1],
                                             ro.horizon) for r in range(args.repeats)])
                pair = envs * U + uavs
                sd.extend(scores.std(0, ddof=1).tolist())
                means = scores.mean(0)
                count = np.bincount(pair, minlength=E * U)[pair]
                adv = np.stack([r - np.bincount(pair, r, minlength=E * U)[pair] / count
                                for r in scores])
                adv_sd.extend(adv.std(0, ddof=1).tolist())
                adv_mag.extend(np.abs(adv.mean(0)).tolist())
                spread.extend(np.std(means[pair == q], ddof=1) for q in np.unique(pair))
                for n in agree:
                    if 2 * n <= args.repeats:
                        agree[n].append(retest(scores, pair, n))
                print(f"t {t}: {np.unique(pair).size} uncertain UAVs, sd "
                      f"{np.mean(sd):.2f} spread {np.mean(spread):.2f} "
                      f"adv_sd {np.mean(adv_sd):.2f} "
                      f"adv {np.mean(adv_mag):.2f} agree "
                      + " ".join(f"{n}:{np.mean(v):.3f}" for n, v in agree.items() if v),
                      flush=True)
                write_summary(args, argv, c, sd, spread, adv_sd, adv_mag, agree, t)
        sim.step(ro.act(obs, sim))


if __name__ == "__main__":
    import sys

    main(sys.argv[1:])
