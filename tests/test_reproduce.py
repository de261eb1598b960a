"""scripts/reproduce.py and uavsb3.experiments: the quick sweep end to end, resuming, shipped
policies, the rollout row's cells (only where asked, the other cells from the cache), the Ray
backend, and the simultaneous EPG variant."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np
import pytest
from helpers import load_script

from uavsb3 import A2CLSTM, ScenarioConfig, evaluate, make_vec_env
from uavsb3.core.io import atomic_save_model
from uavsb3.core.sim import UAVSim
from uavsb3.evaluation.bound import coverage_upper_bound
from uavsb3.experiments.figures import Cell, make_cells, run_cell, run_cells
from uavsb3.schedulers import EPGScheduler, make_scheduler
from uavsb3.schedulers.card import card_for, find_policy, load_policy, write_card

ROOT = Path(__file__).resolve().parents[1]
SMALL = dict(lstm_hidden_size=8, branch_features_dim=8, conv_channels=(4, 4))


def _script():
    return load_script("reproduce")


def ship_a2c(folder: Path, preset: str = "paper-uniform", charge_kj: float = 1.0,
             name: str | None = None, seed: int = 0) -> Path:
    """An (untrained) A2CLSTM shipped with its card, as the lead ships trained ones."""
    cfg = ScenarioConfig.preset(preset, n_uavs=12, charge_kj=charge_kj, horizon=20)
    model = A2CLSTM("DualEnergyCnnLstmPolicy", make_vec_env(cfg, n_envs=1, seed=0),
                    buffer_size=12, seed=seed, policy_kwargs=SMALL)
    name = name or f"a2c_lstm_{preset}_k{charge_kj:g}"
    path = atomic_save_model(model, folder / f"{name}.zip")
    write_card(path, card_for(model, cfg, preset=preset, command="tests/test_reproduce.py"))
    return path


def _rows(path: Path) -> list[dict[str, str]]:
    with open(path, newline="") as fh:
        return list(csv.DictReader(fh))


def test_quick_figure_end_to_end(tmp_path, capsys):
    out, none = tmp_path / "results", tmp_path / "no_policies"
    assert _script().main(["--figure", "2", "--quick", "--out", str(out), "--no-progress",
                           "--policies", str(none)]) == 0
    for name in ("fig2_quick.csv", "fig2_quick_episodes.csv", "fig2_quick.png",
                 "figures_quick.md"):
        assert (out / name).is_file(), name
    assert not (out / "fig2.csv").exists()  # --quick never writes over the full sweep
    rows = _rows(out / "fig2_quick.csv")
    assert len(rows) == 2 * 12  # U in {4, 8} x 12 methods (6 learned families), k = 1
    by = {(r["method"], int(r["n_uavs"])): r for r in rows}

    # Every number is evaluate's (or the bound's) on the same seeds.
    seeds = [0, 1, 2]
    cfg = ScenarioConfig.preset("paper-uniform", n_uavs=8, charge_kj=1.0, horizon=60)
    for method in ("epg", "epg-simultaneous", "greedy", "serve"):
        res = evaluate(make_scheduler(method), cfg, seeds)
        assert float(by[method, 8]["coverage_ratio_mean"]) == pytest.approx(
            res.values("coverage_ratio").mean(), rel=1e-5)
        assert float(by[method, 8]["residual_energy_ratio_mean"]) == pytest.approx(
            res.values("residual_energy_ratio").mean(), rel=1e-5)
    assert float(by["bound", 8]["coverage_ratio_mean"]) == pytest.approx(
        np.mean([coverage_upper_bound(cfg, seed=s).value for s in seeds]), rel=1e-5)
    for method in ("mlp_dagger", "mlp_exit", "dual_dagger", "dual_exit", "a2c_lstm", "drqn",
                   "rollout"):
        assert by[method, 4]["status"] == "skipped"
        assert by[method, 4]["coverage_ratio_mean"] == ""
        assert "no shipped policy" in by[method, 4]["note"]
    md = (out / "figures_quick.md").read_text()
    assert "no shipped policy" in md and "cannot check" in md and "claims: summary" in md
    assert "| 8 |" in md and "python scripts/reproduce.py --figure 2 --quick" in md
    assert "--figure 2 --quick" in (out / "fig2_quick_command.txt").read_text()
    assert "--no-progress --policies " + str(none) + "` (Fig. 2) (scripts/reproduce.py)" in md
    png = (out / "fig2_quick.png").read_bytes()
    assert png[:8] == b"\x89PNG\r\n\x1a\n"
    import matplotlib.image

    assert matplotlib.image.imread(out / "fig2_quick.png").shape[0] > 300
    assert "24 cells (24 run now" in capsys.readouterr().out


def test_rollout_row_only_where_asked_and_other_cells_from_the_cache(tmp_path, capsys):
    """The rollout row over the shipped MLP student: only at --rollout-uavs (default U <= 12),
    labelled complete information, outside the learned families' claims; adding it to a
    cached sweep runs only its own cells."""
    out = tmp_path / "results"
    common = ["--figure", "2", "--quick", "--out", str(out), "--no-progress", "--policies",
              str(ROOT / "policies"), "--horizon", "12", "--seeds", "2", "--uavs", "4", "16"]
    main = _script().main
    assert main([*common, "--methods", "mlp_dagger", "epg"]) == 0
    assert "4 cells (4 run now, 0 from the cache)" in capsys.readouterr().out
    assert main([*common, "--methods", "mlp_dagger", "epg", "rollout"]) == 0  # default U <= 12
    assert "5 cells (1 run now, 4 from the cache)" in capsys.readouterr().out
    rows = _rows(out / "fig2_quick.csv")
    roll = [r for r in rows if r["method"] == "rollout"]
    assert [(r["n_uavs"], r["status"]) for r in roll] == [("4", "ok")]
    assert roll[0]["label"] == "rollout over MLP student (complete info)"
    assert roll[0]["note"].startswith("complete information (reads the simulator)")
    mlp = next(r for r in rows if r["method"] == "mlp_dagger" and r["n_uavs"] == "4")
    assert roll[0]["source"] == mlp["source"]  # the base: the MLP row's card of the cell
    md = (out / "figures_quick.md").read_text()
    claims = md.split("### The paper's claims (a) and (b)")[1].split("### ")[0]
    assert "rollout" not in claims
    info = md.split("### Complete-information methods: the rollout row")[1].split("### ")[0]
    assert "| 1 | 4 |" in info and "| 1 | 16 |" not in info
    assert "- Ran at: k = 1: U = 4 (" in info
    assert main([*common, "--methods", "mlp_dagger", "epg", "rollout", "--rollout-uavs",
                 "16", "--rollout-rates", "1"]) == 0
    assert "5 cells (1 run now, 4 from the cache)" in capsys.readouterr().out
    assert [r["n_uavs"] for r in _rows(out / "fig2_quick.csv") if r["method"] == "rollout"] \
        == ["16"]
    assert main([*common, "--methods", "rollout", "--rollout-uavs", "4", "16",
                 "--rollout-rates", "2"]) == 2  # k = 1 is not among --rollout-rates
    assert "no cells to run: the rollout row runs only" in capsys.readouterr().err



def test_report_only_rebuilds_figures_md_from_the_csvs(tmp_path, capsys):
    """--report-only evaluates nothing: figures.md from the CSVs in --out is the one the run
    wrote, its paired verdicts made on the episodes CSV (no verdict without it)."""
    out = tmp_path / "results"
    main = _script().main
    assert main(["--figure", "3", "--quick", "--out", str(out), "--no-progress", "--policies",
                 str(tmp_path / "none"), "--methods", "epg", "greedy", "serve", "drqn",
                 "--horizon", "15"]) == 0
    ran = (out / "figures_quick.md").read_text()
    capsys.readouterr()
    assert main(["--report-only", "--quick", "--out", str(out)]) == 0
    assert "figures_quick.md rebuilt from Fig. 3's CSVs" in capsys.readouterr().out
    rebuilt = (out / "figures_quick.md").read_text()
    assert "; rebuilt from their CSVs by `python scripts/reproduce.py --report-only --quick " \
        "--out " in rebuilt
    assert rebuilt.split("\n", 3)[3] == ran.split("\n", 3)[3]  # all but the "Written by" line
    (out / "fig3_quick_episodes.csv").unlink()
    assert main(["--report-only", "--quick", "--out", str(out)]) == 2
    assert "the verdicts need the per-seed values of fig3_quick_episodes.csv" in \
        capsys.readouterr().err
    assert main(["--report-only", "--out", str(out)]) == 2  # no full-sweep CSV there
    assert "no fig<N>.csv in" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        main(["--out", str(out)])  # neither --figure nor --report-only
    assert "--figure: required unless --report-only" in capsys.readouterr().err

def test_resumes_from_the_cell_cache(tmp_path, monkeypatch):
    # run_cells looks run_cell up in the module that defines both (the package re-exports it)
    import uavsb3.experiments.figures.cells as ex

    cells = make_cells(3, rates=(1.0,), uavs=(4, 6), methods=("serve", "greedy", "a2c_lstm"),
                       seeds=(0, 1), horizon=15, policies_dir=str(tmp_path / "none"))
    cache = tmp_path / "cache"
    first = run_cells(cells, cache, progress=False)
    calls: list[str] = []
    real = ex.run_cell
    monkeypatch.setattr(ex, "run_cell", lambda c: calls.append(c.key()) or real(c))
    again = run_cells(cells, cache, progress=False)
    # Only the skipped cells (no policy yet: cheap, and one may have appeared) rerun.
    assert sorted(calls) == sorted(c.key() for c in cells if c.method == "a2c_lstm")
    strip = ("cached", "seconds")
    assert [{k: v for k, v in r.items() if k not in strip} for r in again] == \
        [{k: v for k, v in r.items() if k not in strip} for r in first]
    # A crash mid-write leaves a broken file, a lost cell leaves none: both rerun.
    (cache / f"{cells[0].key()}.json").write_text('{"status": "ok", "epis')
    (cache / f"{cells[1].key()}.json").unlink()
    calls.clear()
    run_cells(cells, cache, progress=False)
    assert set(calls) == {cells[0].key(), cells[1].key()} | {
        c.key() for c in cells if c.method == "a2c_lstm"}
    assert not list(cache.glob(".*.tmp"))


def test_shipped_policy_cells_and_refit(tmp_path):
    policies = tmp_path / "policies"
    policies.mkdir()
    path = ship_a2c(policies)
    ship_a2c(policies, charge_kj=2.0)  # another k: never picked for k = 1
    ship_a2c(policies, preset="paper-clustered")  # another preset
    cfg = ScenarioConfig.preset("paper-uniform", n_uavs=20, charge_kj=1.0, horizon=10)
    assert find_policy("a2c_lstm", cfg, policies, preset="paper-uniform") == path
    assert find_policy("drqn", cfg, policies) is None

    cell = Cell(2, "a2c_lstm", 1.0, 20, 10, (3, 4), str(policies))
    rec = run_cell(cell)
    assert rec["status"] == "ok" and rec["source"] == str(path)
    want = evaluate(load_policy(path, cfg), cfg, [3, 4])
    assert [e["coverage_ratio"] for e in rec["episodes"]] == pytest.approx(
        list(want.values("coverage_ratio")))
    # A re-shipped policy (new weights) invalidates the cached cell.
    cache = tmp_path / "cache"
    run_cells([cell], cache, progress=False)
    assert run_cells([cell], cache, progress=False)[0]["cached"]
    ship_a2c(policies, seed=1)
    assert not run_cells([cell], cache, progress=False)[0]["cached"]


@pytest.mark.slow  # Ray: make test-slow installs it and runs this (tests/conftest.py)
def test_ray_backend_matches_local(tmp_path, local_ray):
    cells = make_cells(2, rates=(0.5,), uavs=(4,), methods=("greedy", "serve", "bound"),
                       seeds=(0, 1), horizon=12, policies_dir=str(tmp_path / "none"))
    local = run_cells(cells, tmp_path / "local", progress=False)
    remote = run_cells(cells, tmp_path / "ray", backend="ray", progress=False)
    assert [r["episodes"] for r in remote] == [r["episodes"] for r in local]
    assert sorted(p.name for p in (tmp_path / "ray").iterdir()) == sorted(
        f"{c.key()}.json" for c in cells)


def test_bad_backend_and_method():
    with pytest.raises(ValueError, match="backend"):
        run_cells([], "unused", backend="dask", progress=False)
    with pytest.raises(ValueError, match="method"):
        Cell(2, "ppo", 1.0, 4, 10, (0,))
    with pytest.raises(ValueError, match="figure"):
        Cell(4, "epg", 1.0, 4, 10, (0,))


def test_epg_simultaneous_best_responds_to_the_standing_profile():
    """Each UAV of the simultaneous variant plays what the turn-order EPG would play were it
    first in the order: a best response to the standing profile, blind to this slot."""
    cfg = ScenarioConfig.preset("paper-uniform", n_uavs=10, charge_kj=1.0, horizon=200)
    sim = UAVSim(cfg, n_envs=3)
    sim.reset(seeds=[0, 1, 2])
    simult = make_scheduler("epg-simultaneous")
    assert simult.simultaneous and "simultaneous=True" in repr(simult)
    simult.reset(3, config=cfg)
    ar, moved = np.arange(3), 0
    for _ in range(60):
        # The turn-order round from the same standing profile and safety latch.
        probe = EPGScheduler()
        probe.reset(3, config=cfg)
        probe._standing = simult._standing.copy()
        probe._returning = None if simult._returning is None else simult._returning.copy()
        a_seq, _ = probe.play_round(sim)
        a_sim = simult.act(sim.observe(), sim)
        first = np.argsort(sim.turn_rank(), axis=1)[:, 0]
        assert np.array_equal(a_sim[ar, first], a_seq[ar, first])
        moved += int((a_sim != a_seq).sum())
        sim.step(a_sim)
    assert moved > 0  # later UAVs do react differently in turn order


def _simultaneous_gap(cfg: ScenarioConfig, seeds: list[int]) -> float:
    simult = evaluate(make_scheduler("epg-simultaneous"), cfg, seeds)
    turn = evaluate(make_scheduler("epg"), cfg, seeds)
    return turn.values("coverage_ratio").mean() - simult.values("coverage_ratio").mean()


def test_epg_simultaneous_covers_less_than_turn_order_epg():
    # The paper's scenario scaled down a quarter: 50 kJ and T = 250 keep its five battery
    # lengths per episode (the gap opens once the UAVs have to charge; with the full 200 kJ a
    # 250-slot episode never does). Measured on seeds 500-503: gaps 0.15, 0.11, 0.17, 0.26.
    cfg = ScenarioConfig.preset("paper-uniform", n_uavs=12, charge_kj=1.0, battery_kj=50.0,
                                horizon=250)
    assert _simultaneous_gap(cfg, [500, 501, 502, 503]) > 0.1
    with pytest.raises(ValueError, match="simultaneous"):
        EPGScheduler(simultaneous="yes")
    json.dumps(run_cell(Cell(2, "epg-simultaneous", 1.0, 4, 8, (0,))))  # plain JSON record


@pytest.mark.slow
def test_epg_simultaneous_covers_less_on_the_papers_scenario():
    # A probe measured 0.25-0.30 against 0.42 (2026-12-15, 4c7a624; U = 12, k = 1, T = 1000).
    cfg = ScenarioConfig.preset("paper-uniform", n_uavs=12, charge_kj=1.0)
    assert _simultaneous_gap(cfg, [500, 501]) > 0.1


@pytest.mark.slow  # Ray: make test-slow installs it and runs this (tests/conftest.py)
def test_reproduce_cli_on_ray_writes_what_the_local_backend_writes(tmp_path, local_ray):
    """scripts/reproduce.py --backend ray, on a local Ray, a shipped policy's cells included:
    the same per-seed records as --backend local."""
    policies = tmp_path / "policies"
    ship_a2c(policies)
    outputs = {}
    for backend in ("local", "ray"):
        out = tmp_path / backend
        assert _script().main(["--figure", "2", "--quick", "--out", str(out), "--no-progress",
                               "--policies", str(policies), "--backend", backend]) == 0
        outputs[backend] = [{k: v for k, v in row.items() if k != "seconds"}
                            for row in _rows(out / "fig2_quick_episodes.csv")]
    assert outputs["ray"] == outputs["local"]
    assert any(r["method"] == "a2c_lstm" and r["coverage_ratio"] for r in outputs["ray"])
