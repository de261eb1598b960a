"""Can a network learn a teacher's switches from the local observation?

The clones keep their own action at 90-93 % of the slots where their teacher would switch
(``clone_disagreement.py``). This probe asks whether that is a matter of fitting or of what
the observation says. A shipped clone executes every slot of ``--train-fields`` and
``--test-fields`` episodes (DAgger's student-executed fields); the teacher labels every
UAV-slot (``warm_start.collect``). A fresh 3-layer MLP (``--width`` units) on the flat
observation, the student's input, is trained with masked cross-entropy on the first ``n``
training fields for each ``n`` of ``--sizes``, and measured, by its most probable action, on
the held-out fields and on the first training block:

- ``hold``: accuracy where the label repeats the UAV's previous action;
- ``switch``: accuracy where the label differs from it (the teacher relocates or changes
  what it does), and ``switch_kept_prev``: the share of those where the net keeps the
  previous action instead;
- ``false_switch``: where the label repeats, the share the net would change (= 1 − hold).

A switch accuracy that is high on the training fields and low on held-out ones, and grows
little with the number of fields, says that the switch states the observation shows do not
carry over from one field to another: more of the same data does not teach them.

``--lags 1 2 4 8`` asks the same of the UAV's own history: the net's input is then the
observation of this slot and of the slots ``lag`` before it (the first slot's where the
episode is younger), all of it what the UAV saw itself. A memory (the dual's LSTM, switched
off in the shipped students) could at best learn what these lags show.

``--rank`` asks it of a convention: the net's input also holds the UAV's position in this
slot's turn order (``UAVSim.turn_rank()`` / (U − 1), 0 acts first). The order is a pure
function of the episode's key, the slot and the UAV's index (docs/model.md §4), so a UAV
that shares the key with its swarm could know it without communicating; EPG revises in that
order, and the env's credit and charging rules use it. The paper's observation does not
hold it.

Run: ``python research/probes/switch_learnability.py --card
policies/mlp_dagger-paper-uniform-U12-k1.zip --sizes 8 32 128 --epochs 8 --out
research/results/2026-12-18/switch_learnability_uniform.yml``
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np
import torch as th

from uavsb3 import ScenarioConfig, load_policy
from uavsb3.core.io import atomic_write_yaml
from uavsb3.core.sim import UAVSim
from uavsb3.evaluation.runner import parse_seeds
from uavsb3.policies.masking import mask_logits
from uavsb3.schedulers.card import read_card, with_card_observation, with_card_window
from uavsb3.training.imitation import student_config
from uavsb3.training.warm_start import collect

Samples = tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]  # obs, masks, labels, prev


def with_lags(obs: np.ndarray, lags: tuple[int, ...]) -> np.ndarray:
    """``(N, T, F)`` trajectories to ``(N, T, F × (1 + len(lags)))``: each slot's observation
    followed by those ``lag`` slots earlier (slot 0's where ``t < lag``)."""
    T = obs.shape[1]
    return np.concatenate([obs, *(obs[:, np.maximum(np.arange(T) - lag, 0)] for lag in lags)],
                          axis=-1)


def turn_ranks(config: ScenarioConfig, seeds: list[int]) -> np.ndarray:
    """``(len(seeds) × U, T)`` each UAV's turn rank / (U − 1) at every slot of the episodes
    of ``seeds``, env-major like :func:`collect`'s trajectories. The order does not depend
    on the actions, so an idle copy of the sim at each slot index gives the episode's."""
    sim = UAVSim(config, n_envs=len(seeds))
    sim.reset(seeds=list(seeds))
    ranks = np.empty((config.horizon, len(seeds) * config.n_uavs), dtype=np.float32)
    for t in range(config.horizon):
        sim.t[:] = t
        ranks[t] = sim.turn_rank().ravel() / max(config.n_uavs - 1, 1)
    return ranks.T


def labelled(policy, teacher: str, config: ScenarioConfig, seeds: list[int],
             batch: int = 16, lags: tuple[int, ...] = (), rank: bool = False) -> Samples:
    """Every UAV-slot of ``seeds``, executed by ``policy``, labelled by ``teacher``; with
    ``lags``, the observation carries the UAV's earlier ones (:func:`with_lags`), with
    ``rank`` its turn rank in the slot (:func:`turn_ranks`) as a last feature."""
    parts = []
    for i in range(0, len(seeds), batch):
        # whole episodes as chunks: chunk k is UAV trajectory k, so the lags stay in it
        d = collect(policy, teacher, config, seeds[i:i + batch], beta=0.0,
                    chunk=config.horizon)
        obs = with_lags(d.obs.reshape(*d.labels.shape, -1), lags)
        if rank:
            obs = np.concatenate([obs, turn_ranks(config, seeds[i:i + batch])[..., None]
                                  .astype(obs.dtype)], axis=-1)
        parts.append((obs.reshape(d.labels.size, -1), d.masks.reshape(-1, d.masks.shape[-1]),
                      d.labels.reshape(-1), d.prev.reshape(-1)))
    return tuple(np.concatenate([p[k] for p in parts]) for k in range(4))


def accuracy(net: th.nn.Module, data: Samples) -> dict[str, float]:
    """The shares of the module doc, of ``net``'s most probable (masked) action."""
    obs, masks, labels, prev = data
    with th.no_grad():
        pred = np.concatenate([
            mask_logits(net(th.as_tensor(obs[i:i + 65536].astype(np.float32))),
                        th.as_tensor(masks[i:i + 65536])).argmax(-1).numpy()
            for i in range(0, len(labels), 65536)])
    right, switch = pred == labels, labels != prev
    def share(x: np.ndarray) -> float:
        return round(float(x.mean()), 4) if x.size else float("nan")
    return {"all": share(right), "hold": share(right[~switch]), "switch": share(right[switch]),
            "switch_kept_prev": share((pred == prev)[switch]),
            "false_switch": share((pred != prev)[~switch])}


def train(data: Samples, width: int, epochs: int, seed: int = 0,
          report=None) -> th.nn.Module:
    """A 3-layer ReLU MLP fitted to ``data``'s labels by masked cross-entropy (Adam 1e-3,
    batches of 1024; labels the mask rules out are left out); ``report(epoch, net)`` after
    epochs 1, 2, 4, 8, 16 and the last."""
    obs, masks, labels, _ = data
    th.manual_seed(seed)
    net = th.nn.Sequential(th.nn.Linear(obs.shape[1], width), th.nn.ReLU(),
                           th.nn.Linear(width, width), th.nn.ReLU(),
                           th.nn.Linear(width, width), th.nn.ReLU(),
                           th.nn.Linear(width, masks.shape[1]))
    opt = th.optim.Adam(net.parameters(), lr=1e-3)
    valid = np.nonzero(np.take_along_axis(masks, labels[:, None], 1)[:, 0])[0]
    rng = np.random.default_rng(seed)
    for epoch in range(1, epochs + 1):
        order = rng.permutation(valid)
        for i in range(0, len(order), 1024):
            b = np.sort(order[i:i + 1024])
            logits = mask_logits(net(th.as_tensor(obs[b].astype(np.float32))),
                                 th.as_tensor(masks[b]))
            loss = th.nn.functional.cross_entropy(logits, th.as_tensor(labels[b]))
            opt.zero_grad()
            loss.backward()
            opt.step()
        if report is not None and (epoch in (1, 2, 4, 8, 16) or epoch == epochs):
            report(epoch, net)
    return net


def learning_curve(card: str, teacher: str, config: ScenarioConfig, train_seeds: list[int],
                   test_seeds: list[int], sizes: list[int], width: int, epochs: int,
                   log=print, lags: tuple[int, ...] = (), rank: bool = False) -> list[dict]:
    """One row per (training size, reported epoch); see the module doc."""
    if sorted(sizes) != sizes or sizes[-1] > len(train_seeds) or sizes[0] < 1:
        raise ValueError(f"sizes: expected increasing field counts in 1..{len(train_seeds)}, "
                         f"got {sizes}")
    card_data = read_card(card)
    config = with_card_observation(card_data, with_card_window(card_data, config))
    policy = load_policy(card, config).policy
    if any(lag < 1 for lag in lags):
        raise ValueError(f"lags: expected slot counts >= 1, got {list(lags)}")
    test = labelled(policy, teacher, config, test_seeds, lags=lags, rank=rank)
    blocks, done = [], 0
    for n in sizes:
        blocks.append(labelled(policy, teacher, config, train_seeds[done:n], lags=lags,
                               rank=rank))
        done = n
    rows = []
    for j, n in enumerate(sizes):
        data = tuple(np.concatenate([b[k] for b in blocks[:j + 1]]) for k in range(4))
        start = time.time()

        def report(epoch, net, n=n, data=data, start=start):
            rows.append({"fields": n, "samples": int(len(data[2])), "epoch": epoch,
                         "train_first_block": accuracy(net, blocks[0]),
                         "held_out": accuracy(net, test),
                         "seconds": round(time.time() - start, 1)})
            log(rows[-1])
        train(data, width, epochs, report=report)
    return rows


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--card", required=True, help="the shipped clone that executes the fields")
    p.add_argument("--teacher", default="epg")
    p.add_argument("--preset", default="paper-uniform")
    p.add_argument("--n-uavs", type=int, default=12)
    p.add_argument("--charge-kj", type=float, default=1.0)
    p.add_argument("--train-fields", default="7100-7227")
    p.add_argument("--test-fields", default="7300-7315")
    p.add_argument("--sizes", type=int, nargs="+", default=[8, 32, 128])
    p.add_argument("--width", type=int, default=256)
    p.add_argument("--epochs", type=int, default=8)
    p.add_argument("--lags", type=int, nargs="*", default=[],
                   help="also show the UAV its observations this many slots back")
    p.add_argument("--rank", action="store_true",
                   help="also show the UAV its position in the slot's turn order")
    p.add_argument("--out", type=Path, required=True)
    args = p.parse_args()
    th.set_num_threads(1)
    config = student_config(ScenarioConfig.preset(args.preset, n_uavs=args.n_uavs,
                                                  charge_kj=args.charge_kj))
    train_seeds, test_seeds = parse_seeds(args.train_fields), parse_seeds(args.test_fields)
    if set(train_seeds) & set(test_seeds):
        p.error("--train-fields and --test-fields overlap")
    start = time.time()
    rows = learning_curve(args.card, args.teacher, config, train_seeds, test_seeds,
                          args.sizes, args.width, args.epochs, lags=tuple(args.lags),
                          rank=args.rank)
    atomic_write_yaml(args.out, {"card": args.card, "teacher": args.teacher,
                                 "preset": args.preset, "n_uavs": args.n_uavs,
                                 "charge_kj": args.charge_kj, "train_fields": args.train_fields,
                                 "test_fields": args.test_fields, "width": args.width,
                                 "epochs": args.epochs, "lags": args.lags, "rank": args.rank,
                                 "rows": rows,
                                 "wall_s": round(time.time() - start, 1)})


if __name__ == "__main__":
    main()
