"""The bad-input table: one table, one parametrized test.

Every row feeds one bad input to the project (a ``ScenarioConfig`` field, a YAML file, an env
call, a CLI argument, a corrupt policy file or card) and expects a clear error: the right
exception type, a message naming what is wrong (the row's regex), raised by the project's own
code rather than from deep inside numpy/torch, and no file on disk created, changed or removed
(the test's folder, where each row runs, is snapshotted before and after).
"""

from __future__ import annotations

import dataclasses
import hashlib
import importlib.util
import json
import math
import os
import re
import traceback
import zipfile
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from uavsb3 import RewardConfig, ScenarioConfig

ROOT = Path(__file__).resolve().parents[1]
SMALL = dict(grid=(4, 4), n_uavs=2, horizon=5, n_stations=1, slots=(1, 2))
_DEEP = ("/numpy/", "/torch/", "/scipy/", "/gymnasium/", "/supersuit/", "/pettingzoo/",
         "/stable_baselines3/", "/sb3_contrib/", "/yaml/")


@dataclass(frozen=True)
class Row:
    """One bad input: ``run(folder)`` must raise ``exc`` whose message matches ``match``.

    ``setup(folder)`` prepares files first (not part of the snapshot comparison). For CLI rows
    ``exc`` is ``SystemExit`` and ``match`` is searched in stderr.
    """

    id: str
    run: Callable[[Path], Any]
    exc: type[BaseException]
    match: str
    setup: Callable[[Path], None] | None = None


ROWS: list[Row] = []


def row(id: str, run, exc, match, setup=None) -> None:
    ROWS.append(Row(id, run, exc, match, setup))


# ---------------------------------------------------------------------- ScenarioConfig fields
def cfg(**kw):
    return lambda folder: ScenarioConfig(**{**SMALL, **kw})


SCENARIO_BAD: dict[str, list[tuple[Any, str]]] = {
    "grid": [((0, 4), r"grid\[0\]"), ("4x4", "grid"), ((4,), "grid"), ((4.5, 4), r"grid\[0\]"),
             ((4, 101), r"grid\[1\]")],
    "cell_m": [(0, "cell_m"), (-1.0, "cell_m"), (float("nan"), "cell_m"), ("25", "cell_m")],
    "n_uavs": [(0, "n_uavs"), (2.5, "n_uavs"), (True, "n_uavs"), (1001, "n_uavs")],
    "demand": [("zipf", "demand"), (np.ones((3, 3), dtype=int), r"demand.*shape \(3, 3\)"),
               (-np.ones((4, 4), dtype=int), "demand: expected non-negative"),
               (np.full((4, 4), 1.5), "demand.*float64")],
    "uniform_demand": [(-1, "uniform_demand"), (1.5, "uniform_demand")],
    "stations": [([(0, 0)], r"stations\[0\]"), ([(4, 0, 3)], r"stations\[0\]\.row"),
                 ([(0, -1, 3)], r"stations\[0\]\.col"), ([(0, 0, 0)], r"stations\[0\]\.slots"),
                 ([(0, 0, 1), (0, 0, 2)], "at most one station per cell"),
                 ("here", r"stations")],
    "n_stations": [(-1, "n_stations"), (17, "n_stations")],
    "slots": [((0, 3), r"slots\[0\]"), ((3, 2), "slots: expected lo <= hi"), ((3,), "slots")],
    "battery_kj": [(0, "battery_kj"), (float("inf"), "battery_kj")],
    "initial_positions": [("center", "initial_positions"), ([(0, 0)], "initial_positions"),
                          ([(0, 0), (4, 0)], r"initial_positions\[1\]\.row")],
    "initial_battery": [("empty", "initial_battery"), (1.5, "initial_battery"),
                        ((0.8, 0.2), "initial_battery: expected lo <= hi"),
                        ((0.1, 0.2, 0.3), "initial_battery")],
    "serve_kj": [(0, "serve_kj"), (500.0, "serve_kj")],
    "fly_kj": [(-1.0, "fly_kj"), (500.0, "fly_kj")],
    "charge_kj": [(0, "charge_kj"), (201.0, "charge_kj")],
    "service_radius_m": [(-1.0, "service_radius_m")],
    "obs_radius_m": [(10.0, "obs_radius_m")],
    "horizon": [(0, "horizon"), (1.5, "horizon")],
    "obs_own_action": [("yes", "obs_own_action"), (2, "obs_own_action")],
    "obs_last_action": [("yes", "obs_last_action"), (2, "obs_last_action")],
    "obs_neighbours": [("yes", "obs_neighbours"), (2, "obs_neighbours")],
    "obs_intents": [("yes", "obs_intents"), (2, "obs_intents")],
    "failures": [("half", "failures"), ({"at_slot": 2}, "failures"),
                 ({"at_slot": 2, "fraction": 1.5}, "failures.fraction"),
                 ({"at_slot": -1, "fraction": 0.5}, "failures.at_slot"),
                 ({"at_slot": 5, "fraction": 0.5}, r"failures.at_slot.*\[0, 4\]"),
                 ({"slots": [1], "uavs": [0, 1]}, "same length"),
                 ({"slots": [1], "uavs": [5]}, r"failures.uavs\[0\]"),
                 ({"slots": [1, 2], "uavs": [1, 1]}, "each UAV at most once"),
                 ({"slots": "1", "uavs": [1]}, "failures.slots"),
                 ({"rate": -0.1}, "failures.rate"), ({"rate": float("nan")}, "failures.rate"),
                 ({"rate": 0.1, "fraction": 0.5}, "failures"),
                 ({"rate": 0.1, "when": 3}, r"unknown key\(s\) \['when'\]")],
    "rewards": [("x", "rewards"), ({"bonus": 1}, r"rewards: unknown field\(s\) \['bonus'\]"),
                ({"fly": float("nan")}, "rewards.fly"), ({"serve_scale": -1}, "serve_scale")],
}
REWARD_BAD: dict[str, Any] = {f.name: "lots" for f in dataclasses.fields(RewardConfig)}
REWARD_BAD.update(station_shaping=-1.0, energy_potential=-0.5, shaping_gamma=0.0,
                  team_coverage=-1.0)

for _field, _cases in SCENARIO_BAD.items():
    for _i, (_value, _match) in enumerate(_cases):
        row(f"config.{_field}[{_i}]", cfg(**{_field: _value}), ValueError, _match)
for _field, _value in REWARD_BAD.items():
    row(f"config.rewards.{_field}", lambda folder, f=_field, v=_value: RewardConfig(**{f: v}),
        ValueError, re.escape(f"rewards.{_field}"))
row("config.unknown_kwarg", cfg(colour="red"), TypeError, "colour")
row("config.from_dict.unknown", lambda folder: ScenarioConfig.from_dict({"colour": 1}),
    ValueError, r"unknown field\(s\) \['colour'\]")
row("config.preset.unknown", lambda folder: ScenarioConfig.preset("paper-flat"), ValueError,
    "preset: expected one of")
row("config.replace.bad", lambda folder: ScenarioConfig(**SMALL).replace(n_uavs=-2),
    ValueError, "n_uavs")


# ---------------------------------------------------------------------- YAML files
def yaml_file(text: str) -> Callable[[Path], None]:
    return lambda folder: (folder / "s.yml").write_text(text)


def from_yaml(folder: Path):
    return ScenarioConfig.from_yaml(folder / "s.yml")


YAML_BAD = [
    ("unknown_key", "n_uavs: 4\ncolour: red\n", r"unknown field\(s\) \['colour'\]"),
    ("unknown_key_with_preset", "preset: paper-uniform\ncolour: red\n", "colour"),
    ("wrong_type_n_uavs", "n_uavs: twelve\n", "n_uavs"),
    ("wrong_type_grid", "grid: big\n", "grid"),
    ("wrong_type_rewards", "rewards: [1, 2]\n", "rewards"),
    ("demand_shape", "grid: [2, 2]\ndemand: [[1, 2, 3], [1, 2, 3]]\n", r"demand.*\(2, 3\)"),
    ("demand_negative", "grid: [2, 2]\ndemand: [[1, -2], [1, 2]]\n", "non-negative"),
    ("demand_float", "grid: [2, 2]\ndemand: [[1, 2.5], [1, 2]]\n", "demand"),
    ("demand_ragged", "grid: [2, 2]\ndemand: [[1, 2], [1]]\n", "demand.*rows of different"),
    ("demand_text", "grid: [2, 2]\ndemand: [[a, b], [c, d]]\n", "demand"),
    ("station_off_grid", "grid: [4, 4]\nstations: [[4, 1, 3]]\n", r"stations\[0\]\.row"),
    ("station_negative", "grid: [4, 4]\nstations: [[1, -1, 3]]\n", r"stations\[0\]\.col"),
    ("station_zero_slots", "grid: [4, 4]\nstations: [[1, 1, 0]]\n", r"stations\[0\]\.slots"),
    ("slot_range_zero", "slots: [0, 0]\n", r"slots\[0\]"),
    ("zero_time_slots", "horizon: 0\n", "horizon"),
    ("not_a_mapping", "- 1\n- 2\n", "expected a mapping"),
    ("syntax_error", "n_uavs: [4\n", "not valid YAML"),
    ("failures_bad", "failures: {at_slot: 3, fraction: 2}\n", "failures.fraction"),
    ("failures_off_grid_uav", "n_uavs: 2\nfailures: {slots: [0], uavs: [2]}\n",
     r"failures.uavs\[0\]"),
    ("preset_unknown", "preset: paper-flat\n", "preset: expected one of"),
    ("preset_bad_override", "preset: paper-uniform\nn_uavs: 0\n", "n_uavs"),
]
for _id, _text, _match in YAML_BAD:
    row(f"yaml.{_id}", from_yaml, ValueError, _match, setup=yaml_file(_text))
row("yaml.missing_file", from_yaml, ValueError, "no such file")
row("yaml.binary", from_yaml, ValueError, "not valid YAML",
    setup=lambda folder: (folder / "s.yml").write_bytes(b"\xff\xfe\x00bad"))


# ---------------------------------------------------------------------- env calls
def pz_step(action: Any, agent: str | None = "uav_0", drop: bool = False,
            reset: bool = True):
    def run(folder: Path):
        from uavsb3 import parallel_env

        env = parallel_env(ScenarioConfig(**SMALL))
        if reset:
            env.reset(seed=0)
        actions = {a: 0 for a in env.possible_agents}
        if drop:
            actions.pop("uav_1")
        if agent is not None:
            actions[agent] = action
        env.step(actions)
    return run


def vec_step(backend: str, actions: Callable[[int], Any], reset: bool = True):
    def run(folder: Path):
        from uavsb3 import make_vec_env

        venv = make_vec_env(ScenarioConfig(**SMALL), n_envs=2, backend=backend, seed=0)
        if reset:
            venv.reset()
        venv.step(actions(venv.num_envs))
    return run


PZ_BAD = [
    ("shape", np.array([1, 2]), "uav_0"), ("dtype_str", "serve", "uav_0"),
    ("dtype_float", 1.5, "uav_0"), ("range_high", 11, r"\[0, 10\]"),
    ("range_low", -1, r"\[0, 10\]"), ("nan", float("nan"), "uav_0"),
    ("none", None, "uav_0"), ("bool", True, "uav_0"),
]
for _id, _action, _match in PZ_BAD:
    row(f"env.pettingzoo.{_id}", pz_step(_action), ValueError, _match)
row("env.pettingzoo.unknown_agent", pz_step(0, agent="uav_9"), ValueError, "uav_9")
row("env.pettingzoo.missing_agent", pz_step(0, agent=None, drop=True), ValueError, "uav_1")
row("env.pettingzoo.not_reset", pz_step(0, reset=False), RuntimeError, "reset")

VEC_BAD = [
    ("shape", lambda n: np.zeros((n, 2), dtype=int), "shape"),
    ("shape_short", lambda n: np.zeros(n - 1, dtype=int), "shape"),
    ("dtype_str", lambda n: np.array(["serve"] * n), "actions"),
    ("dtype_float", lambda n: np.full(n, 1.5), "integer action ids"),
    ("range_high", lambda n: np.full(n, 11), r"\[0, 10\]"),
    ("range_low", lambda n: np.full(n, -1), r"\[0, 10\]"),
    ("nan", lambda n: np.full(n, np.nan), "actions"),
    ("object", lambda n: np.array([None] * n), "actions"),
]
for _backend in ("native", "supersuit"):
    for _id, _actions, _match in VEC_BAD:
        row(f"env.vec_{_backend}.{_id}", vec_step(_backend, _actions), ValueError, _match)
row("env.vec_native.n_envs", lambda folder: __import__("uavsb3").make_vec_env(
    ScenarioConfig(**SMALL), n_envs=0), ValueError, "n_envs")
row("env.vec.backend", lambda folder: __import__("uavsb3").make_vec_env(
    ScenarioConfig(**SMALL), backend="ray"), ValueError, "backend")
row("env.vec.config_type", lambda folder: __import__("uavsb3").make_vec_env(42), ValueError,
    "config")
row("env.pettingzoo.render_mode", lambda folder: __import__("uavsb3").parallel_env(
    render_mode="human"), ValueError, "render_mode")


# ---------------------------------------------------------------------- CLI arguments
def _script(name: str):
    spec = importlib.util.spec_from_file_location(f"_bad_{name}", ROOT / "scripts" / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def cli(name: str, *argv: str):
    def run(folder: Path):
        args = [a.replace("{folder}", str(folder)) for a in argv]
        code = _script(name).main(args)
        raise SystemExit(code)
    return run


TRAIN = ("--algo", "a2c_lstm", "--timesteps", "10", "--n-uavs", "2", "--no-progress",
         "--run-dir", "{folder}/run")
TRAIN_BAD = [
    ("algo_unknown", ("--algo", "sac"), "--algo"),
    ("algo_missing", ("--timesteps", "10"), "--algo"),
    ("n_uavs_zero", (*TRAIN, "--n-uavs", "0"), "--n-uavs"),
    ("n_uavs_text", (*TRAIN, "--n-uavs", "abc"), "--n-uavs"),
    ("charge_negative", (*TRAIN, "--charge-kj", "-1"), "--charge-kj"),
    ("charge_too_big", (*TRAIN, "--charge-kj", "500"), "charge_kj"),
    ("timesteps_zero", (*TRAIN, "--timesteps", "0"), "--timesteps"),
    ("seed_negative", (*TRAIN, "--seed", "-1"), "--seed"),
    ("n_envs_zero", (*TRAIN, "--n-envs", "0"), "--n-envs"),
    ("preset_unknown", (*TRAIN, "--preset", "paper-flat"), "--preset"),
    ("yaml_missing", (*TRAIN, "--scenario-yaml", "{folder}/none.yml"), "--scenario-yaml"),
    ("yaml_bad", (*TRAIN, "--scenario-yaml", "{folder}/s.yml"), "colour"),
    ("hyperparams_missing", (*TRAIN, "--hyperparams", "{folder}/none.yml"), "hyperparams"),
    ("set_no_equals", (*TRAIN, "--set", "gamma"), "--set: expected key=value"),
    ("set_unknown_hyperparameter", (*TRAIN, "--set", "gama=0.9"), "gama"),
    ("set_bad_scenario", (*TRAIN, "--set", "scenario.horizon=0"), "horizon"),
    ("set_unknown_scenario_field", (*TRAIN, "--set", "scenario.colour=1"), "colour"),
    ("checkpoint_freq_zero", (*TRAIN, "--checkpoint-freq", "0"), "--checkpoint-freq"),
    ("run_dir_not_empty", (*TRAIN[:-1], "{folder}/full"), "not empty"),
    ("unknown_flag", (*TRAIN, "--learning-rate", "1"), "unrecognized arguments"),
    ("policies_without_evaluation", (*TRAIN, "--eval-freq", "0", "--policies", "x"),
     "policies_dir: 'x' is read only by the evaluation"),
    ("critic_warmup_without_warm_start", (*TRAIN, "--critic-warmup", "100"),
     "critic_warmup: 100 UAV-steps .* pass .*--warm-start"),
    ("n_timesteps_set_beside_timesteps", (*TRAIN, "--set", "n_timesteps=20"),
     r"n_timesteps: --set n_timesteps=20 would take no effect beside .*--timesteps"),
    ("warm_start_mapping_without_warm_start",
     (*TRAIN, "--hyperparams", str(ROOT / "uavsb3/hyperparams/drqn_recipe.yml"),
      "--hyperparams-entry", "dqfd"), "warm_start.eval_every, .*read only with a warm start"),
    ("resume_missing", ("--resume", "{folder}/nothing"), "--resume: no such run folder"),
    ("resume_not_a_run", ("--resume", "{folder}/full"), "--resume: .* not a run folder"),
    ("resume_with_algo", ("--resume", "{folder}/full", "--algo", "drqn"), "drop --algo"),
]


def train_setup(folder: Path) -> None:
    (folder / "s.yml").write_text("colour: red\n")
    (folder / "full").mkdir()
    (folder / "full" / "notes.txt").write_text("keep me")


for _id, _argv, _match in TRAIN_BAD:
    row(f"cli.train.{_id}", cli("train", *_argv), SystemExit, _match, setup=train_setup)

EVAL = ("--n-uavs", "2", "--horizon", "3", "--seeds", "0", "--no-bound")
EVAL_BAD = [
    ("scheduler_unknown", ("--scheduler", "oracle"), "--scheduler"),
    ("n_uavs_zero", ("--scheduler", "greedy", *EVAL, "--n-uavs", "0"), "n_uavs"),
    ("n_uavs_text", ("--scheduler", "greedy", *EVAL, "--n-uavs", "two"), "--n-uavs"),
    ("charge_zero", ("--scheduler", "greedy", *EVAL, "--charge-kj", "0"), "charge_kj"),
    ("seeds_text", ("--scheduler", "greedy", *EVAL, "--seeds", "x"), "seeds"),
    ("seeds_reversed", ("--scheduler", "greedy", *EVAL, "--seeds", "5-2"), "seeds"),
    ("horizon_zero", ("--scheduler", "greedy", *EVAL, "--horizon", "0"), "horizon"),
    ("preset_unknown", ("--scheduler", "greedy", *EVAL, "--preset", "x"), "--preset"),
    ("model_missing_arg", ("--scheduler", "model", *EVAL), "--model"),
    ("model_missing_file", ("--scheduler", "model", "--model", "{folder}/none.zip", *EVAL),
     "no such file"),
    ("model_not_a_zip", ("--scheduler", "model", "--model", "{folder}/p/text.zip", *EVAL),
     "not a readable zip"),
    ("model_trust_pickle_missing", ("--scheduler", "model", "--trust-pickle", "--model",
                                    "{folder}/none.zip", *EVAL), "--model|path"),
    ("model_trust_pickle_corrupt", ("--scheduler", "model", "--trust-pickle", "--algo",
                                    "a2c_lstm", "--model", "{folder}/p/text.zip", *EVAL),
     "--model"),
    ("csv_is_a_folder", ("--scheduler", "greedy", *EVAL, "--csv", "{folder}/p"), "--csv"),
]


def eval_setup(folder: Path) -> None:
    (folder / "p").mkdir()
    (folder / "p" / "text.zip").write_text("not a zip")
    (folder / "p" / "text.json").write_text(json.dumps(_CARD))


for _id, _argv, _match in EVAL_BAD:
    row(f"cli.evaluate.{_id}", cli("evaluate", *_argv), SystemExit, _match, setup=eval_setup)


# ---------------------------------------------------------------------- Python API calls
def _api(name: str):
    from uavsb3.core import UAVSim
    from uavsb3.evaluation import evaluate, parse_seeds
    from uavsb3.schedulers import make_scheduler
    from uavsb3.training.run import load_hyperparams, train

    small = ScenarioConfig(**SMALL)
    greedy = make_scheduler("greedy")
    return {
        "evaluate.scheduler": lambda: evaluate(object(), small, [0]),
        "evaluate.config": lambda: evaluate(greedy, "paper", [0]),
        "evaluate.seeds_empty": lambda: evaluate(greedy, small, []),
        "evaluate.n_episodes": lambda: evaluate(greedy, small, [0], n_episodes=0),
        "evaluate.batch_size": lambda: evaluate(greedy, small, [0], batch_size=0),
        "make_scheduler.name": lambda: make_scheduler("oracle"),
        "make_scheduler.epg_gamma": lambda: make_scheduler("epg", gamma=-1.0),
        "parse_seeds.text": lambda: parse_seeds("a-b"),
        "parse_seeds.bool": lambda: parse_seeds([True]),
        "sim.n_envs": lambda: UAVSim(small, 0),
        "train.algo": lambda: train("sac", small, 10, 0),
        "train.seed": lambda: train("a2c_lstm", small, 10, -1),
        "train.timesteps": lambda: train("a2c_lstm", small, 0, 0),
        "train.n_envs": lambda: train("a2c_lstm", small, 10, 0, n_envs=0),
        "train.unknown_hyperparameter": lambda: train("a2c_lstm", small, 10, 0,
                                                      sets={"gama": 0.9}),
        "hyperparams.algo": lambda: load_hyperparams("sac"),
        "hyperparams.file": lambda: load_hyperparams("a2c_lstm", path="none.yml"),
        # Settings that would take no effect (they used to vanish without a word).
        "train.warm_start_mapping_without_warm_start": lambda: train(
            "a2c_lstm", small, 10, 0, hyperparams={"warm_start": {"teacher": "greedy"}}),
        "train.warm_start_set_without_warm_start": lambda: train(
            "a2c_lstm", small, 10, 0, sets={"warm_start.teacher": "greedy"}),
        "train.warm_start_settings_without_warm_start": lambda: train(
            "drqn", small, 10, 0, warm_start_settings={"pretrain_steps": 5}),
        "train.critic_warmup_without_warm_start": lambda: train(
            "a2c_lstm", small, 10, 0, critic_warmup=60),
        "train.demo_loss_without_demonstrations": lambda: train(
            "drqn", small, 10, 0, sets={"demo_fraction": 0.5, "demo_margin": 0.5}),
        "train.seed_in_hyperparams": lambda: train("a2c_lstm", small, 10, 0,
                                                   sets={"seed": 5}),
        "train.verbose_in_hyperparams": lambda: train("drqn", small, 10, 0,
                                                      hyperparams={"verbose": 1}),
        "train.n_timesteps_set_beside_timesteps": lambda: train(
            "a2c_lstm", small, 10, 0, sets={"n_timesteps": 20}),
        "train.n_envs_set_beside_n_envs": lambda: train("a2c_lstm", small, 10, 0, n_envs=1,
                                                        sets={"n_envs": 2}),
        "train.checkpoint_freq_set_beside_it": lambda: train(
            "a2c_lstm", small, 10, 0, checkpoint_freq=5, sets={"checkpoint_freq": 0}),
        "train.hyperparams_entry_of_a_mapping": lambda: train(
            "a2c_lstm", small, 10, 0, hyperparams={"learning_starts": 0},
            hyperparams_entry="paper"),
        "train.policies_dir_without_evaluation": lambda: train(
            "a2c_lstm", small, 10, 0, eval_freq=0, policies_dir="elsewhere"),
        "train.dagger_unknown_setting": lambda: train(
            "a2c_lstm", small, 10, 0, warm_start="greedy",
            warm_start_settings={"roundz": 1}),
        "train.dagger_epochs_without_rounds": lambda: train(
            "a2c_lstm", small, 10, 0, warm_start="greedy",
            warm_start_settings={"rounds": 0, "epochs": 2}),
        "train.dagger_batch_samples_on_chunks": lambda: train(
            "a2c_lstm", small, 10, 0, warm_start="greedy",
            warm_start_settings={"batch_samples": 64}),
        "train.dqfd_unknown_setting": lambda: train(
            "drqn", small, 10, 0, warm_start="epg", warm_start_settings={"rounds": 1}),
        "train.dqfd_dagger_steps_without_rounds": lambda: train(
            "drqn", small, 10, 0, warm_start="epg", warm_start_settings={"dagger_steps": 5}),
    }[name]()


API_BAD = [
    ("evaluate.scheduler", "scheduler"), ("evaluate.config", "config"),
    ("evaluate.seeds_empty", "seeds"), ("evaluate.n_episodes", "n_episodes"),
    ("evaluate.batch_size", "batch_size"), ("make_scheduler.name", "scheduler: expected"),
    ("make_scheduler.epg_gamma", "gamma"), ("parse_seeds.text", "seeds"),
    ("parse_seeds.bool", "seeds"), ("sim.n_envs", "n_envs"), ("train.algo", "algo"),
    ("train.seed", "seed"), ("train.timesteps", "timesteps"), ("train.n_envs", "n_envs"),
    ("train.unknown_hyperparameter", "gama"), ("hyperparams.algo", "algo"),
    ("hyperparams.file", "hyperparams: no such file"),
    ("train.warm_start_mapping_without_warm_start",
     r"warm_start.teacher: the hyperparameters' warm_start mapping is read only with a warm "
     r"start; pass warm_start='greedy' or 'epg' \(--warm-start\)"),
    ("train.warm_start_set_without_warm_start", "warm_start.teacher: set, but no warm start"),
    ("train.warm_start_settings_without_warm_start",
     "warm_start.pretrain_steps: set, but no warm start"),
    ("train.critic_warmup_without_warm_start",
     "critic_warmup: 60 UAV-steps of critic warm-up run only after a warm start"),
    ("train.demo_loss_without_demonstrations",
     "demo_margin, demo_fraction: DQfD's loss settings are read only with demonstrations; "
     "pass warm_start='epg'"),
    ("train.seed_in_hyperparams", "seed is not read from the hyperparameters .*--seed"),
    ("train.verbose_in_hyperparams", "verbose is not read from the hyperparameters"),
    ("train.n_timesteps_set_beside_timesteps",
     r"n_timesteps: --set n_timesteps=20 would take no effect beside timesteps=10 "
     r"\(--timesteps\)"),
    ("train.n_envs_set_beside_n_envs", r"n_envs: --set n_envs=2 .* \(--n-envs\)"),
    ("train.checkpoint_freq_set_beside_it",
     r"checkpoint_freq: --set checkpoint_freq=0 .* \(--checkpoint-freq\)"),
    ("train.hyperparams_entry_of_a_mapping", "hyperparams_entry: 'paper' names an entry"),
    ("train.policies_dir_without_evaluation",
     r"policies_dir: 'elsewhere' is read only by the evaluation callback.*\(--eval-freq\)"),
    ("train.dagger_unknown_setting", "warm_start.roundz: not a DAgger setting"),
    ("train.dagger_epochs_without_rounds",
     "warm_start.epochs: read only by DAgger rounds after round 0, and rounds is 0"),
    ("train.dagger_batch_samples_on_chunks",
     "warm_start.batch_samples: read only when the student trains on single samples"),
    ("train.dqfd_unknown_setting", "warm_start.rounds: not a DQfD setting"),
    ("train.dqfd_dagger_steps_without_rounds",
     "warm_start.dagger_steps: read only by DAgger rounds, and dagger_rounds is 0"),
]
for _id, _match in API_BAD:
    row(f"api.{_id}", lambda folder, n=_id: _api(n), ValueError, _match)


# ---------------------------------------------------------------------- policy files and cards
_CARD: dict[str, Any] = {}
_ZIP: dict[str, bytes] = {}


@pytest.fixture(scope="module", autouse=True)
def shipped_policy(tmp_path_factory):
    """One tiny (untrained) shipped policy: its zip bytes and card, for the rows below."""
    import torch as th
    from sb3_contrib import RecurrentPPO

    from uavsb3 import make_vec_env
    from uavsb3.core.io import atomic_save_model
    from uavsb3.policies import DualEnergyCnnLstmPolicy
    from uavsb3.schedulers.card import card_for

    th.manual_seed(0)
    config = ScenarioConfig(**SMALL)
    model = RecurrentPPO(DualEnergyCnnLstmPolicy, make_vec_env(config, seed=0), n_steps=4,
                         batch_size=8, seed=0,
                         policy_kwargs=dict(lstm_hidden_size=4, branch_features_dim=4,
                                            conv_channels=(2, 2)))
    path = atomic_save_model(model, tmp_path_factory.mktemp("ship") / "p.zip")
    _ZIP["ok"] = path.read_bytes()
    _CARD.update(card_for(model, config, preset=None, command="test"))


def _with_members(**members: bytes | None) -> bytes:
    import io

    out = io.BytesIO()
    with zipfile.ZipFile(io.BytesIO(_ZIP["ok"])) as zin, zipfile.ZipFile(out, "w") as zout:
        for item in zin.infolist():
            if item.filename in members:
                if members[item.filename] is not None:
                    zout.writestr(item.filename, members[item.filename])
            else:
                zout.writestr(item, zin.read(item.filename))
    return out.getvalue()


def policy_files(zip_bytes: Callable[[], bytes] | None = None,
                 card: Callable[[dict], Any] | None = None, card_text: str | None = None):
    def setup(folder: Path) -> None:
        (folder / "p.zip").write_bytes(_ZIP["ok"] if zip_bytes is None else zip_bytes())
        if card_text is not None:
            (folder / "p.json").write_text(card_text)
        else:
            value = _CARD if card is None else card(json.loads(json.dumps(_CARD)))
            if value is not None:
                (folder / "p.json").write_text(json.dumps(value))
    return setup


def load(folder: Path, config: ScenarioConfig | None = None):
    from uavsb3 import load_policy

    return load_policy(folder / "p.zip", config)


def _pth_bytes(obj: Any) -> bytes:
    import io

    import torch as th

    buf = io.BytesIO()
    th.save(obj, buf)
    return buf.getvalue()


def _set(path: str, value: Any) -> Callable[[dict], dict]:
    def edit(card: dict) -> dict:
        node, *rest = path.split(".")
        target = card
        for key in [node, *rest][:-1]:
            target = target[key]
        target[[node, *rest][-1]] = value
        return card
    return edit


def _drop(key: str) -> Callable[[dict], dict]:
    return lambda card: {k: v for k, v in card.items() if k != key}


POLICY_BAD = [
    # Cut in half, the zip's own directory is gone; what remains may even read as a zip
    # (policy.pth is a zip itself), which then lacks policy.pth.
    ("zip_truncated", policy_files(lambda: _ZIP["ok"][: len(_ZIP["ok"]) // 2]),
     "not a readable zip|no 'policy.pth' member"),
    ("zip_truncated_tail", policy_files(lambda: _ZIP["ok"][:-20]),
     "not a readable zip|no 'policy.pth' member: not an SB3 save, or a truncated one"),
    ("zip_empty", policy_files(lambda: b""), "not a readable zip"),
    ("zip_text", policy_files(lambda: b"hello"), "not a readable zip"),
    ("zip_no_weights", policy_files(lambda: _with_members(**{"policy.pth": None})),
     "no 'policy.pth'"),
    ("weights_truncated", policy_files(lambda: _with_members(**{"policy.pth": _pth_bytes(
        {"w": __import__("torch").zeros(3)})[:40]})), r"policy\.pth refused"),
    ("weights_garbage", policy_files(lambda: _with_members(**{"policy.pth": os.urandom(256)})),
     r"policy\.pth refused"),
    ("weights_not_a_dict", policy_files(lambda: _with_members(**{"policy.pth": _pth_bytes(
        [1, 2, 3])})), "not a state_dict"),
    ("weights_wrong_keys", policy_files(lambda: _with_members(**{"policy.pth": _pth_bytes(
        {"w": __import__("torch").zeros(3)})})), "does not match.*missing"),
    ("zip_missing", lambda folder: (policy_files()(folder), (folder / "p.zip").unlink()),
     "no such file"),
    ("card_missing", policy_files(card=lambda c: None), "card: no such file"),
    ("card_empty", policy_files(card_text=""), "not valid JSON"),
    ("card_truncated", policy_files(card_text='{"algo": "a2c_'), "not valid JSON"),
    ("card_not_object", policy_files(card=lambda c: [c]), "expected a JSON object"),
    ("card_nan", policy_files(card_text='{"uav_steps": NaN}'), "NaN is not allowed"),
    ("card_missing_field", policy_files(card=_drop("policy_class")),
     r"missing field\(s\) \['policy_class'\]"),
    ("card_unknown_field", policy_files(card=_set("pickle", "x")),
     r"unknown field\(s\) \['pickle'\]"),
    ("card_deterministic_type", policy_files(card=_set("deterministic", "yes")),
     "'deterministic' must be bool"),
    ("card_uav_steps_bool", policy_files(card=_set("uav_steps", True)), "'uav_steps' must be"),
    ("card_policy_class", policy_files(card=_set("policy_class", "builtins.eval")),
     "policy_class 'builtins.eval' is not one of"),
    ("card_algo", policy_files(card=_set("algo", "drqn")), "does not train"),
    ("card_kwarg_class", policy_files(card=_set("policy_kwargs.activation_fn",
                                                {"__class__": "os.system"})),
     "os.system.*not one a card may name"),
    ("card_kwargs_wrong", policy_files(card=_set("policy_kwargs.lstm_hidden_size", 0)),
     "policy_kwargs"),
    ("card_kwargs_unknown", policy_files(card=_set("policy_kwargs.colour", 1)),
     "policy_kwargs"),
    ("card_obs_shape", policy_files(card=_set("observation_space.shape", [4, -9, 9])),
     "observation_space.shape"),
    ("card_obs_low", policy_files(card=_set("observation_space.low", [0, 1])),
     "observation_space.low"),
    ("card_obs_dtype", policy_files(card=_set("observation_space.dtype", "uint8")),
     "observation_space.dtype"),
    ("card_action_space", policy_files(card=_set("action_space", {"n": "11"})),
     "action_space"),
    ("card_version", policy_files(card=_set("card_version", 99)), "card_version 99"),
    ("card_scenario", policy_files(card=_set("scenario", {"preset": None})),
     "scenario is missing"),
    ("card_channels", policy_files(card=_set("obs_channels", ["demand", "slots", "mask",
                                                              "battery"])),
     "channel layout"),
    ("card_action_n", policy_files(card=_set("action_space", {"n": 5})), "does not match|shape"),
]
for _id, _setup, _match in POLICY_BAD:
    row(f"policy.{_id}", load, ValueError, _match, setup=_setup)
row("policy.scenario_window", lambda folder: load(folder, ScenarioConfig(
    **{**SMALL, "obs_radius_m": 137.5})), ValueError, r"observation space.*\(4, 11, 11\)",
    setup=policy_files())
row("policy.write_card_nan", lambda folder: __import__("uavsb3.schedulers.card").schedulers.card
    .write_card(folder / "new.json", {**_CARD, "wall_time_s": math.nan}), ValueError,
    "not finite")


# ---------------------------------------------------------------------- the test
def snapshot(folder: Path) -> dict[str, str]:
    out = {}
    for path in sorted(folder.rglob("*")):
        rel = str(path.relative_to(folder))
        out[rel] = (hashlib.sha256(path.read_bytes()).hexdigest() if path.is_file()
                    else "<dir>")
    return out


@pytest.mark.parametrize("case", ROWS, ids=[r.id for r in ROWS])
def test_bad_input(case: Row, tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)  # a CLI's default output folders would land here
    if case.setup is not None:
        case.setup(tmp_path)
    capsys.readouterr()
    before = snapshot(tmp_path)
    with pytest.raises(case.exc) as info:
        case.run(tmp_path)
    if case.exc is SystemExit:
        assert info.value.code == 2, f"exit code {info.value.code}"
        message = capsys.readouterr().err
        assert "Traceback" not in message
    else:
        message = str(info.value)
        innermost = traceback.extract_tb(info.tb)[-1].filename
        assert not any(part in innermost for part in _DEEP), (
            f"raised from deep inside a library ({innermost}): {message}")
    assert re.search(case.match, message, flags=re.S), f"{case.match!r} not in {message!r}"
    assert snapshot(tmp_path) == before, "a file on disk was created, changed or removed"


def test_the_table_covers_every_config_field():
    fields = {f.name for f in dataclasses.fields(ScenarioConfig)}
    assert fields <= set(SCENARIO_BAD), f"no bad-input row for {sorted(fields - set(SCENARIO_BAD))}"
    assert {f.name for f in dataclasses.fields(RewardConfig)} <= set(REWARD_BAD)


def test_table_size():
    print(f"bad-input table: {len(ROWS)} rows")
    assert len(ROWS) >= 150
