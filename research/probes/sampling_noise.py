"""Does a shipped sampled policy gain from another dependence of its random draws?

A sampled policy draws each UAV's action by the inverse CDF of its masked distribution at a
uniform number ``u``. The card's sampler takes ``u`` independent across UAVs and slots. The
samplers here keep every ``u`` uniform (so each UAV's action at each slot has the policy's
own distribution: the policy is unchanged, only the joint law of the draws differs) and
change how the numbers depend on each other:

- ``iid``: the card's sampler;
- ``ar1:RHO``: each UAV's numbers are correlated in time, ``u_t = Φ(z_t)`` with
  ``z_t = ρ z_{t−1} + √(1 − ρ²) ε_t`` (a Gaussian AR(1) copula): a UAV keeps to its
  quantile, so it dithers less between near-equal actions;
- ``cell``: the UAVs over one cell share one number (a public coin per cell and slot: they
  choose alike, e.g. a serving pair leaves together);
- ``swarm``: all UAVs of a field share one number;
- ``swarm-strat``: the swarm's numbers are stratified, ``u = (rank + v) / U`` with a fresh
  random rank per slot (a Latin hypercube: fewer UAVs take a rare action at the same slot
  than independent draws give); each UAV needs only its own rank, which a shared seed gives,
  as the turn order's;
- ``cell-strat``: stratified among the UAVs over one cell (a UAV does not see how many share
  its cell, so this one is information only, not a decentralised sampler).

Coverage on ``--seeds`` (tuning seeds, never the card seeds) and each sampler's paired
difference to ``iid`` are written to ``--out``.

Run: ``python research/probes/sampling_noise.py --policy
policies/dual_exit-paper-uniform-U12-k1.zip --seeds 520-535 --samplers iid ar1:0.5 ar1:0.9
cell swarm swarm-strat cell-strat
--out research/results/2026-12-18/sampling_noise_dual_uniform.yml``
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np
from scipy.special import ndtr

from uavsb3 import evaluate, load_policy
from uavsb3.core.io import atomic_write_yaml
from uavsb3.core.sim import N_ACTIONS, UAVSim
from uavsb3.evaluation.runner import mean_ci, paired_difference, parse_seeds
from uavsb3.schedulers.card import card_preset_config, read_card
from uavsb3.schedulers.policy import check_obs, draw_at

Uniforms = Callable[[np.random.Generator, UAVSim], np.ndarray]  # -> (E, U) numbers in [0, 1)


def cells(sim: UAVSim) -> np.ndarray:
    """``(E, U)`` index of the cell each UAV is over."""
    return sim.row_col[..., 0] * sim.config.grid[1] + sim.row_col[..., 1]


def stratified(rng: np.random.Generator, groups: np.ndarray) -> np.ndarray:
    """``(E, U)`` uniforms stratified within each group of each row: the ``n`` members of a
    group take the strata ``[k/n, (k+1)/n)`` in a random order, one number in each."""
    E, U = groups.shape
    order = np.lexsort((rng.random((E, U)), groups), axis=1)  # by group, random inside
    g = np.take_along_axis(groups, order, axis=1)
    first = np.ones((E, U), dtype=bool)
    first[:, 1:] = g[:, 1:] != g[:, :-1]
    start = np.maximum.accumulate(np.where(first, np.arange(U), 0), axis=1)
    pos = np.arange(U) - start
    size = np.zeros((E, U), dtype=np.int64)
    for e in range(E):  # members per group, looked up per member
        _, inverse, counts = np.unique(g[e], return_inverse=True, return_counts=True)
        size[e] = counts[inverse]
    u = np.empty((E, U))
    np.put_along_axis(u, order, (pos + rng.random((E, U))) / size, axis=1)
    return u


def sampler(name: str) -> Callable[[], Uniforms]:
    """A factory of fresh samplers (one per evaluation: the AR(1) state starts anew)."""
    if name.startswith("ar1:"):
        rho = float(name.split(":", 1)[1])
        if not 0 <= rho < 1:
            raise ValueError(f"samplers: expected ar1:RHO with 0 <= RHO < 1, got {name!r}")

        def make_ar1() -> Uniforms:
            state: dict[str, np.ndarray] = {}

            def ar1(rng: np.random.Generator, sim: UAVSim) -> np.ndarray:
                e = rng.standard_normal((sim.n_envs, sim.n_uavs))
                z = state.get("z")
                state["z"] = e if z is None else rho * z + np.sqrt(1 - rho ** 2) * e
                return ndtr(state["z"])
            return ar1
        return make_ar1
    fixed: dict[str, Uniforms] = {
        "iid": lambda rng, sim: rng.random((sim.n_envs, sim.n_uavs)),
        "cell": lambda rng, sim: np.take_along_axis(
            rng.random((sim.n_envs, sim.config.n_cells)), cells(sim), axis=1),
        "swarm": lambda rng, sim: np.repeat(rng.random((sim.n_envs, 1)), sim.n_uavs, axis=1),
        "swarm-strat": lambda rng, sim: stratified(
            rng, np.zeros((sim.n_envs, sim.n_uavs), dtype=np.int64)),
        "cell-strat": lambda rng, sim: stratified(rng, cells(sim)),
    }
    if name not in fixed:
        raise ValueError(f"samplers: expected one of {sorted(fixed)} or ar1:RHO, got {name!r}")
    return lambda: fixed[name]


def with_sampler(path: str, config, name: str):
    """The card's policy, its actions drawn with the numbers of sampler ``name``."""
    scheduler = load_policy(path, config, deterministic=False)
    uniforms = sampler(name)()
    reset = scheduler.reset

    def fresh_reset(*args, **kwargs):
        nonlocal uniforms
        reset(*args, **kwargs)
        uniforms = sampler(name)()

    def act(obs: np.ndarray, sim: UAVSim) -> np.ndarray:
        obs = check_obs(obs)
        E, U = obs.shape[:2]
        masks = sim.action_masks().reshape(E * U, N_ACTIONS)
        logits = scheduler.logits(obs, masks).numpy()
        scheduler.last_logits = logits
        return draw_at(logits, uniforms(scheduler._rng, sim).reshape(-1)).reshape(E, U)

    scheduler.reset, scheduler.act = fresh_reset, act
    return scheduler


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--policy", required=True)
    p.add_argument("--seeds", default="520-535")
    p.add_argument("--samplers", nargs="+", required=True)
    p.add_argument("--out", type=Path, required=True)
    args = p.parse_args(argv)
    for name in args.samplers:
        sampler(name)  # refuse a bad name before the first evaluation
    config = card_preset_config(read_card(args.policy))
    seeds = parse_seeds(args.seeds)
    rows, coverage = [], {}
    for name in args.samplers:
        start = time.time()
        cov = evaluate(with_sampler(args.policy, config, name), config, seeds
                       ).values("coverage_ratio")
        coverage[name] = cov
        mean, lo, hi = mean_ci(cov)
        row = {"sampler": name, "coverage": round(float(mean), 4),
               "ci95": [round(float(lo), 4), round(float(hi), 4)],
               "wall_s": round(time.time() - start, 1)}
        if name != "iid" and "iid" in coverage:
            d = paired_difference(cov, coverage["iid"])
            row["minus_iid"] = {"mean": round(float(d["mean"]), 4),
                                "ci95": [round(float(d["ci_lo"]), 4),
                                         round(float(d["ci_hi"]), 4)],
                                "wilcoxon_p": float(f"{d['wilcoxon_p']:.2g}"),
                                "fields_above": f"{d['above']}/{d['n']}"}
        rows.append(row)
        print(row, flush=True)
    atomic_write_yaml(args.out, {"policy": args.policy, "seeds": args.seeds, "rows": rows})


if __name__ == "__main__":
    main()
