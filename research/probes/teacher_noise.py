"""How much coverage does a teacher lose to a clone-sized share of wrong actions?

The DAgger clones agree with their teacher on 98-99 % of their own UAV-slots, yet cover only
0.88-0.94 of it in closed loop. This probe puts errors into the teacher itself: at every
UAV-slot, with probability ``eps``, the teacher's action is replaced, either by a uniformly
drawn *other* allowed action (``--noise random``) or by the UAV's previous action where that is
still allowed (``--noise stale``: a decision taken one slot late, the kind of error a clone
makes at the teacher's switches). Each env's errors come from its own generator seeded by the
env's seed, so a row is reproducible. The teacher is told the executed actions, as DAgger
tells it (``warm_start.tell_teacher``). The teacher is complete-information (``schedulers/``);
so is the noisy one: it measures the teacher, not a decentralised policy.

Run: ``python research/probes/teacher_noise.py --teacher epg-raster --preset paper-uniform
--seeds 520-527 --eps 0 0.005 0.01 0.02 0.05
--out research/results/2026-12-18/teacher_noise_raster.yml``
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from uavsb3 import ScenarioConfig, evaluate, load_policy
from uavsb3.core.io import atomic_write_yaml
from uavsb3.evaluation.runner import mean_ci, parse_seeds
from uavsb3.schedulers import VARIANTS, make_scheduler
from uavsb3.training.warm_start import tell_teacher

NOISES = ("random", "stale")
_SALT = 0x7E5  # keeps the error draws apart from any generator the teacher itself seeds


class NoisyTeacher:
    """``teacher`` whose action is replaced with probability ``eps`` (see the module doc)."""

    def __init__(self, teacher, eps: float, noise: str) -> None:
        if not 0.0 <= eps <= 1.0:
            raise ValueError(f"eps: expected a probability in [0, 1], got {eps}")
        if noise not in NOISES:
            raise ValueError(f"noise: expected one of {NOISES}, got {noise!r}")
        self.teacher, self.eps, self.noise = teacher, eps, noise
        self.errors = 0
        self.decisions = 0

    def observation_options(self) -> dict:
        """What the wrapped scheduler observes (a policy's card options; none for EPG)."""
        options = getattr(self.teacher, "observation_options", None)
        return options() if callable(options) else {}

    def reset(self, n_envs: int, seeds: Sequence[int | None] | None = None,
              config: ScenarioConfig | None = None) -> None:
        self.teacher.reset(n_envs, seeds, config)
        seeds = [None] * n_envs if seeds is None else list(seeds)
        self.rngs = [np.random.default_rng(None if s is None else [int(s), _SALT]) for s in seeds]
        self.previous = None

    def act(self, obs: np.ndarray, full_state) -> np.ndarray:
        actions = np.array(self.teacher.act(obs, full_state), dtype=np.int64)
        allowed = full_state.action_masks().reshape(actions.shape + (-1,))
        for e, rng in enumerate(self.rngs):
            hit = rng.random(actions.shape[1]) < self.eps
            for u in np.flatnonzero(hit):
                actions[e, u] = self._replacement(e, u, actions[e, u], allowed[e, u], rng)
        self.decisions += actions.size
        self.previous = actions.copy()
        tell_teacher(self.teacher, actions)  # its next slot starts from what was executed
        return actions

    def _replacement(self, e: int, u: int, action: int, allowed: np.ndarray,
                     rng: np.random.Generator) -> int:
        if self.noise == "stale":
            if self.previous is None or not allowed[self.previous[e, u]]:
                return action
            new = int(self.previous[e, u])
        else:
            others = np.flatnonzero(allowed)
            others = others[others != action]
            if others.size == 0:
                return action
            new = int(rng.choice(others))
        self.errors += new != action
        return new


def build(teacher: str, config: ScenarioConfig):
    """The scheduler ``--teacher`` names (a shipped policy acts sampled, as its card says)."""
    if teacher.endswith(".zip"):
        return load_policy(teacher, config)
    if teacher not in ("epg", *VARIANTS):
        raise SystemExit(f"--teacher: expected one of epg, {', '.join(VARIANTS)} or a .zip, "
                         f"got {teacher!r}")
    return make_scheduler(teacher)


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--teacher", default="epg-raster",
                   help=f"one of epg, {', '.join(VARIANTS)}, or a shipped policy's .zip (then the "
                        "errors go into a decentralised policy: is it as fragile?)")
    p.add_argument("--preset", default="paper-uniform")
    p.add_argument("--n-uavs", type=int, default=12)
    p.add_argument("--charge-kj", type=float, default=1.0)
    p.add_argument("--seeds", default="520-527")
    p.add_argument("--eps", type=float, nargs="+", required=True,
                   help="error probabilities; each row is paired with the clean teacher")
    p.add_argument("--noise", choices=NOISES, nargs="+", default=list(NOISES))
    p.add_argument("--out", type=Path, required=True)
    args = p.parse_args()
    config = ScenarioConfig.preset(args.preset, n_uavs=args.n_uavs, charge_kj=args.charge_kj)
    seeds = parse_seeds(args.seeds)
    rows = []
    clean_result = evaluate(build(args.teacher, config), config, seeds)
    clean = clean_result.values("coverage_ratio")
    for noise in args.noise:
        for eps in args.eps:
            start = time.time()
            noisy = NoisyTeacher(build(args.teacher, config), eps, noise)
            result = evaluate(noisy, config, seeds)
            cov = result.values("coverage_ratio")
            mean, lo, hi = mean_ci(cov)
            diff, dlo, dhi = mean_ci(cov - clean)
            rows.append({"noise": noise, "eps": eps, "coverage": round(float(mean), 4),
                         "ci95": [round(float(lo), 4), round(float(hi), 4)],
                         "vs_clean": round(float(mean / clean.mean()), 3),
                         "paired_diff": round(float(diff), 4),
                         "paired_ci95": [round(float(dlo), 4), round(float(dhi), 4)],
                         "changed_share": round(float(noisy.errors) / max(noisy.decisions, 1), 5),
                         # what the UAVs do: the errors barely change it (see docs/rollout.md)
                         **{share: round(float(result.values(share).mean()), 4)
                            for share in ("share_serve", "share_charge", "share_fly",
                                          "share_rest")},
                         "wall_s": round(time.time() - start, 1)})
            print(rows[-1], flush=True)
    atomic_write_yaml(args.out, {"teacher": args.teacher, "preset": args.preset,
                                 "n_uavs": args.n_uavs, "charge_kj": args.charge_kj,
                                 "seeds": args.seeds,
                                 "clean_coverage": round(float(clean.mean()), 4),
                                 "clean_share_serve": round(float(
                                     clean_result.values("share_serve").mean()), 4),
                                 "clean_share_fly": round(float(
                                     clean_result.values("share_fly").mean()), 4),
                                 "rows": rows})


if __name__ == "__main__":
    main()
