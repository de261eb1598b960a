"""A weight average ("model soup") of students fine-tuned from one start.

The hinted KL 0.5 runs of 2026-12-22 (commit 6c5f685) each moved the shipped uniform card a
little (a KL of about 0.01 from it) and none covers more than the card on fresh fields: their gains
on the monitor were the noise of which fields it drew. Students that stay this close to a
common start lie in one basin, where the mean of their weights is itself a good network and
averages their independent errors out (Wortsman et al., 2022, "Model soups"). This writes
that mean as a run folder that ``paired_run.py`` and ``ship_policy.py`` read: ``model.zip``
is the first member's zip with its ``policy.pth`` and ``policy_target.pth`` replaced by the
(weighted) mean of the members'; ``config.yml`` is ``--run``'s record (scenario, algo) with
this command and the members; ``summary.yml`` and ``warm_start.yml`` say what it cost and
is. It prints, and ``config.yml`` keeps, how far each member's weights are from the
first's. The soup acts on its own observation only, like every member.

Run: ``python research/probes/soup.py --members policies/dual_exit-paper-uniform-U12-k1.zip
runs/exit/dual-uniform-adv-hint-kl05-f16-m64-s13/model.zip
runs/exit/dual-uniform-adv-hint-kl05-f16-m64-s14/model.zip --run
runs/exit/dual-uniform-adv-hint-kl05-f16-m64-s13 --out runs/soup/card-s13-s14``
"""

from __future__ import annotations

import argparse
import io
import sys
import zipfile
from pathlib import Path

import torch as th
import yaml

from uavsb3.core.io import atomic_write_bytes, atomic_write_yaml

#: the zip entries that hold network weights (the optimizer's state is the first member's).
WEIGHT_ENTRIES = ("policy.pth", "policy_target.pth")


def _state(zip_path: Path, entry: str) -> dict[str, th.Tensor] | None:
    with zipfile.ZipFile(zip_path) as z:
        if entry not in z.namelist():
            return None
        return th.load(io.BytesIO(z.read(entry)), map_location="cpu", weights_only=True)


def mean_state(states: list[dict[str, th.Tensor]], weights: list[float]) -> dict[str, th.Tensor]:
    """The weighted mean of state dicts with the same keys and shapes (a ``ValueError``
    names the first tensor that differs)."""
    keys = list(states[0])
    for i, s in enumerate(states[1:], start=1):
        if list(s) != keys:
            raise ValueError(f"members: member {i} has other tensors than member 0 "
                             f"({sorted(set(s) ^ set(keys))[:3]}…)")
        for k in keys:
            if s[k].shape != states[0][k].shape or s[k].dtype != states[0][k].dtype:
                raise ValueError(f"members: tensor {k!r} of member {i} is "
                                 f"{tuple(s[k].shape)} {s[k].dtype}, member 0's "
                                 f"{tuple(states[0][k].shape)} {states[0][k].dtype}")
    total = sum(weights)
    out: dict[str, th.Tensor] = {}
    # Keys that name one shared tensor (a features extractor the actor and critic share)
    # get one mean tensor, so that the policy keeps its sharing and the zip its size.
    first_of: dict[tuple[int, tuple[int, ...]], str] = {}
    for k in keys:
        alias = first_of.setdefault((states[0][k].data_ptr(), tuple(states[0][k].shape)), k)
        if alias != k:
            out[k] = out[alias]
        elif not states[0][k].is_floating_point():  # counters: the first member's
            out[k] = states[0][k].clone()
        else:
            out[k] = sum(w * s[k] for w, s in zip(weights, states, strict=True)) / total
    return out


def relative_distance(a: dict[str, th.Tensor], b: dict[str, th.Tensor]) -> float:
    """``‖b − a‖ / ‖a‖`` over every floating-point tensor (how far ``b`` moved from ``a``)."""
    keys = [k for k in a if a[k].is_floating_point()]
    num = sum(float(((b[k] - a[k]) ** 2).sum()) for k in keys)
    return (num / sum(float((a[k] ** 2).sum()) for k in keys)) ** 0.5


def soup_zip(members: list[Path], weights: list[float]) -> tuple[bytes, list[float]]:
    """The first member's zip with every weight entry the members' mean, in memory (so that
    a member that does not fit leaves nothing on disk), and each member's
    :func:`relative_distance` from the first in ``policy.pth``."""
    distances: list[float] = []
    buf = io.BytesIO()
    with zipfile.ZipFile(members[0]) as src, zipfile.ZipFile(buf, "w") as dst:
        for info in src.infolist():  # each entry keeps its own compression
            data = src.read(info)
            if info.filename in WEIGHT_ENTRIES:
                states = [_state(m, info.filename) for m in members]
                if any(s is None for s in states):
                    raise ValueError(f"members: every member must hold {info.filename}")
                mean = mean_state(states, weights)  # checks that the members fit first
                if info.filename == "policy.pth":
                    distances = [relative_distance(states[0], st) for st in states]
                weights_buf = io.BytesIO()
                th.save(mean, weights_buf)
                data = weights_buf.getvalue()
            dst.writestr(info, data)
    return buf.getvalue(), distances


def _wall_s(member: Path) -> float:
    """The training time of a member: its run's ``summary.yml`` (0 for a card: its own
    time is on its card, not counted again)."""
    summary = member.parent / "summary.yml"
    if member.name == "model.zip" and summary.is_file():
        return float(yaml.safe_load(summary.read_text()).get("wall_s", 0.0))
    return 0.0


def write_run_record(args: argparse.Namespace, weights: list[float], distances: list[float],
                     argv: list[str] | None) -> None:
    """``config.yml`` (the ``--run``'s scenario and algo, this command), ``summary.yml`` (the
    members' training time) and ``warm_start.yml`` (what the soup is, in words), as
    ``ship_policy.py --run`` reads a run folder."""
    record = yaml.safe_load((args.run / "config.yml").read_text())
    command = ["research/probes/soup.py", *(sys.argv[1:] if argv is None else argv)]
    atomic_write_yaml(args.out / "config.yml", {**record, "command": command,
                                                "soup_of": [str(m) for m in args.members],
                                                "soup_weights": weights,
                                                "soup_distance_from_first": [
                                                    round(d, 4) for d in distances]})
    atomic_write_yaml(args.out / "summary.yml", {
        "wall_s": round(sum(_wall_s(m) for m in args.members), 1), "num_timesteps": 0})
    parts = ", ".join(f"{m} (weight {w:g})" for m, w in zip(args.members, weights, strict=True))
    atomic_write_yaml(args.out / "warm_start.yml", {
        "description": f"weight average of {len(args.members)} students fine-tuned from one "
                       f"start: {parts}"})


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--members", nargs="+", type=Path, required=True,
                   help="model zips of one architecture, fine-tuned from one start")
    p.add_argument("--weights", nargs="+", type=float, default=None,
                   help="one weight per member (default: equal)")
    p.add_argument("--run", type=Path, required=True,
                   help="a run folder whose config.yml the soup's run folder takes")
    p.add_argument("--out", type=Path, required=True, help="the soup's run folder")
    args = p.parse_args(argv)
    try:
        if len(args.members) < 2:
            raise ValueError(f"members: expected at least two zips, got {len(args.members)}")
        for m in args.members:
            if not m.is_file():
                raise ValueError(f"members: no file {m}")
        weights = args.weights or [1.0] * len(args.members)
        if len(weights) != len(args.members) or min(weights) < 0 or sum(weights) <= 0:
            raise ValueError(f"weights: expected {len(args.members)} non-negative numbers "
                             f"with a positive sum, got {weights}")
        if not (args.run / "config.yml").is_file():
            raise ValueError(f"run: no config.yml in {args.run}")
        blob, distances = soup_zip(args.members, weights)
        args.out.mkdir(parents=True, exist_ok=True)
        atomic_write_bytes(args.out / "model.zip", blob)  # the last good file survives
        write_run_record(args, weights, distances, argv)
    except ValueError as err:
        print(f"soup.py: error: {err}", file=sys.stderr)
        return 2
    print(f"wrote {args.out / 'model.zip'} (mean of {len(args.members)}; relative distance "
          f"from the first member: {', '.join(f'{d:.4f}' for d in distances)})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
