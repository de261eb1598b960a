"""Action shares of DQfD demonstrators: which actions each teacher's
demonstrations hold on the same fields, and the greedy DRQN's own shares in closed loop.

    python research/probes/demo_labels.py --preset paper-clustered --charge-kj 0.5 \
        --teacher epg policies/mlp_dagger-paper-clustered-U4-40-k0.5.zip --fields 4 \
        --argmax [--drqn runs/ship_dqfd_k05c_mlp/drqn-paper-clustered-U12-k0.5.zip]

Prints, per teacher, the share of REST / SERVE / CHARGE / FLY among its actions and its
coverage on the demonstration fields (seeds 100000 + e, as the dqfd recipe's); with
``--argmax`` each shipped-policy teacher again, acting by argmax instead of as its card says.
"""

from __future__ import annotations

import argparse

from uavsb3 import ScenarioConfig, evaluate, load_policy
from uavsb3.schedulers import make_scheduler
from uavsb3.training.dqfd import DEMO_TEACHERS

SHARES = ("rest", "serve", "charge", "fly")


def play(teacher: str, config: ScenarioConfig, seeds: list[int],
         deterministic: bool | None = None) -> tuple[dict, float, float]:
    """``uavsb3.evaluate`` of ``teacher`` on ``seeds``: its action shares, coverage and
    residual energy (means over the fields)."""
    rule = (make_scheduler(teacher) if teacher in DEMO_TEACHERS
            else load_policy(teacher, deterministic=deterministic))
    result = evaluate(rule, config, seeds)
    shares = {k: float(result.values(f"share_{k}").mean()) for k in SHARES}
    return (shares, float(result.values("coverage_ratio").mean()),
            float(result.values("residual_energy_ratio").mean()))


def shares_text(shares: dict) -> str:
    return ", ".join(f"{k} {v:.3f}" for k, v in shares.items())


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--preset", default="paper-clustered")
    p.add_argument("--charge-kj", type=float, default=0.5)
    p.add_argument("--teacher", nargs="+", default=["epg"])
    p.add_argument("--fields", type=int, default=4)
    p.add_argument("--drqn", nargs="*", default=[])
    p.add_argument("--argmax", action="store_true")
    args = p.parse_args()
    config = ScenarioConfig.preset(args.preset, charge_kj=args.charge_kj)
    seeds = [100_000 + e for e in range(args.fields)]
    for teacher in args.teacher:
        sh, cov, _ = play(teacher, config, seeds)
        print(f"{teacher}: coverage {cov:.4f}, {shares_text(sh)}")
        if args.argmax and teacher not in DEMO_TEACHERS:
            sh, cov, _ = play(teacher, config, seeds, deterministic=True)
            print(f"{teacher} (argmax): coverage {cov:.4f}, {shares_text(sh)}")
    for path in args.drqn:
        sh, cov, res = play(path, config, seeds)
        print(f"{path} (greedy): coverage {cov:.4f}, residual energy {res:.3f}, "
              f"{shares_text(sh)}")


if __name__ == "__main__":
    main()
