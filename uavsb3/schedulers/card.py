"""Policy cards and loading a shared policy without unpickling anything.

A shipped policy is two files: ``policies/<name>.zip`` (the SB3 save) and
``policies/<name>.json`` (its *card*, plain JSON). An SB3 ``.zip`` holds ``data`` (JSON whose
entries such as ``policy_class`` and ``observation_space`` are cloudpickled, so reading it runs
whatever code the file's author put there), ``policy.pth`` (the policy's ``state_dict``),
optimizer states and version files. :func:`load_policy` reads **only** ``policy.pth``, with
``torch.load(weights_only=True)`` (PyTorch's restricted unpickler: tensors and plain
containers, nothing else), and rebuilds the policy from the card:

- ``policy_class`` must be one of :data:`POLICY_CLASSES` (the project's policies; an import
  path, never a pickle);
- ``policy_kwargs`` is JSON, classes in it written ``{"__class__": "torch.nn.ReLU"}`` and
  taken from :data:`KWARG_CLASSES` only;
- ``observation_space`` ``{shape, low, high, dtype}`` and ``action_space`` ``{n}`` rebuild the
  gymnasium spaces.

The result is a :class:`~uavsb3.schedulers.base.Scheduler` (:class:`CardPolicyScheduler`) that
acts with the card's ``deterministic`` and applies the action masks of docs/obs.md §8 when the
policy's ``predict`` takes ``action_masks``. A policy is refused, with a message naming the
difference, for a scenario whose observation space, action space or channel layout is not the
card's.

Card fields (every shipped policy's card has them): ``card_version``, ``algo``,
``policy_class``, ``policy_kwargs``, ``observation_space``, ``action_space``,
``obs_channels``, ``scenario`` ``{preset, n_uavs, charge_kj, config}``, ``warm_start``,
``deterministic``, ``command``, ``uav_steps``, ``wall_time_s``, ``commit``, ``coverage``
``{mean, ci95, seeds}``, ``baselines``, optional ``coverage_by_n_uavs`` and ``action_masks``
(default true: apply masks when the policy takes them).
"""

from __future__ import annotations

import importlib
import io
import json
import math
import subprocess
import warnings
import zipfile
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from uavsb3.algorithms.registry import algo_name
from uavsb3.core.config import ScenarioConfig, observation_options
from uavsb3.core.geometry import geometry_for
from uavsb3.core.io import atomic_write_json
from uavsb3.core.sim import (
    LAST_ACTION_CHANNEL_NAMES,
    N_ACTIONS,
    OBS_CHANNEL_NAMES,
    OWN_ACTION_CHANNEL_NAMES,
    obs_channel_names,
)
from uavsb3.schedulers.base import accepts_action_masks, check_obs, observed_config
from uavsb3.schedulers.policy import PolicyScheduler, is_q_policy

if TYPE_CHECKING:
    from uavsb3.core.sim import UAVSim

__all__ = ["write_card", "read_card", "load_policy", "card_for", "check_compatible",
           "with_card_observation", "with_card_window", "card_observation_options",
           "find_policy", "load_shipped",
           "policy_misfit", "card_train_uavs", "card_preset_config", "policy_name_fits",
           "CardPolicyScheduler", "POLICY_CLASSES", "OBS_CHANNELS", "CARD_VERSION", "git_commit",
           "weights_sha256"]

CARD_VERSION = 1

#: The observation channels of docs/obs.md §7, in order (a card's ``obs_channels`` says these,
#: plus the own-last-action ones when its scenario has ``obs_own_action``).
OBS_CHANNELS: tuple[str, ...] = OBS_CHANNEL_NAMES

#: Policy classes a card may name: import path -> algorithms that train it.
_ACTOR_CRITIC = ("a2c_lstm", "recurrent_ppo", "maskable_recurrent_ppo")
POLICY_CLASSES: dict[str, tuple[str, ...]] = {
    "uavsb3.policies.dual_energy.DualEnergyCnnLstmPolicy": _ACTOR_CRITIC,
    "uavsb3.policies.masking.MaskableMlpLstmPolicy": _ACTOR_CRITIC,
    "uavsb3.policies.masking.MaskableCnnLstmPolicy": _ACTOR_CRITIC,
    "sb3_contrib.common.recurrent.policies.RecurrentActorCriticPolicy": _ACTOR_CRITIC,
    "sb3_contrib.common.recurrent.policies.RecurrentActorCriticCnnPolicy": _ACTOR_CRITIC,
    "uavsb3.algorithms.drqn.policies.DualEnergyQPolicy": ("drqn",),
    "uavsb3.policies.local.MaskableLocalMlpPolicy": ("maskable_ppo", "maskable_ppo_demo"),
    "uavsb3.policies.local.MaskableLocalLstmPolicy": _ACTOR_CRITIC,
}

#: Classes a card's ``policy_kwargs`` may name (activations, optimizers).
KWARG_CLASSES: tuple[str, ...] = (
    *(f"torch.nn.modules.activation.{n}" for n in
      ("ReLU", "Tanh", "ELU", "LeakyReLU", "GELU", "SiLU", "Sigmoid", "Identity")),
    "torch.nn.modules.linear.Identity",
    *(f"torch.optim.{m}.{n}" for m, n in
      (("adam", "Adam"), ("adamw", "AdamW"), ("sgd", "SGD"), ("rmsprop", "RMSprop"))),
)

#: The member of an SB3 zip that holds the policy's weights (the only one ever read).
WEIGHTS_MEMBER = "policy.pth"
_MAX_WEIGHTS_BYTES = 2**30
_MAX_CARD_BYTES = 2**22

_REQUIRED: dict[str, tuple[type, ...]] = {
    "algo": (str,), "policy_class": (str,), "policy_kwargs": (dict,),
    "observation_space": (dict,), "action_space": (dict,), "obs_channels": (list,),
    "scenario": (dict,), "warm_start": (str, type(None)), "deterministic": (bool,),
    "command": (str, list), "uav_steps": (int,), "wall_time_s": (int, float, type(None)),
    "commit": (str, type(None)), "coverage": (dict, type(None)),
    "baselines": (dict, type(None)),
}
_OPTIONAL: dict[str, tuple[type, ...]] = {
    "card_version": (int,), "coverage_by_n_uavs": (list, type(None)), "action_masks": (bool,),
    "name": (str,), "notes": (str,), "train_n_uavs": (list, type(None)),
    # how the policy was built: recipe, stage, parents by sha256, commit, each stage's wall
    # time (uavsb3.training.recipes); cards made before recipes have none
    "provenance": (dict,),
    # what the zip beside holds, by content (weights_sha256): one name never silently holds
    # two different sets of weights; written by write_card, checked by load_policy
    "weights_sha256": (str,),
}


class CardError(ValueError):
    """A card or a policy file is malformed, unsafe or does not fit the scenario."""


# ---------------------------------------------------------------------- JSON <-> kwargs
def _class_path(cls: type) -> str:
    return f"{cls.__module__}.{cls.__qualname__}"


def _encode(value: Any, where: str) -> Any:
    if value is None or isinstance(value, (bool, str)):
        return value
    if isinstance(value, (int, np.integer)):
        return int(value)
    if isinstance(value, (float, np.floating)):
        if not math.isfinite(value):
            raise CardError(f"{where}: {value!r} is not finite")
        return float(value)
    if isinstance(value, dict):
        out = {}
        for k, v in value.items():
            if not isinstance(k, str):
                raise CardError(f"{where}: key {k!r} is not a string")
            out[k] = _encode(v, f"{where}.{k}")
        return out
    if isinstance(value, (list, tuple)):
        return [_encode(v, f"{where}[{i}]") for i, v in enumerate(value)]
    if isinstance(value, type):
        path = _class_path(value)
        if path not in KWARG_CLASSES:
            raise CardError(f"{where}: class {path} is not one a card may name "
                            f"(allowed: {list(KWARG_CLASSES)})")
        return {"__class__": path}
    raise CardError(f"{where}: a {type(value).__name__} cannot be stored in a card "
                    "(JSON values and allow-listed classes only)")


def _decode(value: Any, where: str) -> Any:
    if isinstance(value, dict):
        if "__class__" in value:
            path = value["__class__"]
            if len(value) != 1 or path not in KWARG_CLASSES:
                raise CardError(f"{where}: class {path!r} is not one a card may name "
                                f"(allowed: {list(KWARG_CLASSES)})")
            return _import(path)
        return {k: _decode(v, f"{where}.{k}") for k, v in value.items()}
    if isinstance(value, list):
        return [_decode(v, f"{where}[{i}]") for i, v in enumerate(value)]
    return value


def _import(path: str) -> Any:
    module, _, name = path.rpartition(".")
    return getattr(importlib.import_module(module), name)


# ---------------------------------------------------------------------- validation
def _space_of(card: dict[str, Any]) -> tuple[Any, Any]:
    from gymnasium import spaces

    obs = card["observation_space"]
    for key in ("shape", "low", "high"):
        if key not in obs:
            raise CardError(f"observation_space: missing {key!r} (expected shape, low, high)")
    shape = obs["shape"]
    if (not isinstance(shape, list) or not shape
            or not all(isinstance(n, int) and not isinstance(n, bool) and n > 0 for n in shape)):
        raise CardError(f"observation_space.shape: expected a list of positive integers, got "
                        f"{shape!r}")
    dtype = obs.get("dtype", "float32")
    if dtype != "float32":
        raise CardError(f"observation_space.dtype: expected 'float32', got {dtype!r}")
    bounds = []
    for key in ("low", "high"):
        try:
            arr = np.broadcast_to(np.asarray(obs[key], dtype=np.float64), tuple(shape))
        except (ValueError, TypeError) as err:
            raise CardError(f"observation_space.{key}: expected a number or an array of shape "
                            f"{tuple(shape)}, got {obs[key]!r:.80}") from err
        if not np.isfinite(arr).all():
            raise CardError(f"observation_space.{key}: values must be finite")
        bounds.append(arr.astype(np.float32))
    if (bounds[0] > bounds[1]).any():
        raise CardError("observation_space: low must be <= high")
    act = card["action_space"]
    n = act.get("n")
    if isinstance(n, bool) or not isinstance(n, int) or n < 1 or set(act) - {"n"}:
        raise CardError(f"action_space: expected {{'n': positive integer}}, got {act!r}")
    return (spaces.Box(bounds[0], bounds[1], tuple(shape), np.float32), spaces.Discrete(n))


def validate_card(card: Any, source: str = "card") -> dict[str, Any]:
    """Check a card's fields and types; return it. :raises CardError: naming the field."""
    if not isinstance(card, dict):
        raise CardError(f"{source}: expected a JSON object, got {type(card).__name__}")
    missing = [k for k in _REQUIRED if k not in card]
    if missing:
        raise CardError(f"{source}: missing field(s) {missing}")
    unknown = sorted(set(card) - set(_REQUIRED) - set(_OPTIONAL))
    if unknown:
        raise CardError(f"{source}: unknown field(s) {unknown}; allowed: "
                        f"{sorted([*_REQUIRED, *_OPTIONAL])}")
    for key, kinds in {**_REQUIRED, **_OPTIONAL}.items():
        if key in card:
            value = card[key]
            bad_bool = isinstance(value, bool) and bool not in kinds
            if bad_bool or not isinstance(value, kinds):
                names = "/".join("null" if k is type(None) else k.__name__ for k in kinds)
                raise CardError(f"{source}: field {key!r} must be {names}, got "
                                f"{type(value).__name__} {value!r:.80}")
    version = card.get("card_version", CARD_VERSION)
    if version != CARD_VERSION:
        raise CardError(f"{source}: card_version {version} is not supported (this uavsb3 reads "
                        f"version {CARD_VERSION})")
    if card["policy_class"] not in POLICY_CLASSES:
        raise CardError(f"{source}: policy_class {card['policy_class']!r} is not one of the "
                        f"project's policies {sorted(POLICY_CLASSES)}")
    algos = POLICY_CLASSES[card["policy_class"]]
    if card["algo"] not in algos:
        raise CardError(f"{source}: algo {card['algo']!r} does not train "
                        f"{card['policy_class'].rpartition('.')[2]} (expected one of {algos})")
    if card["uav_steps"] < 0:
        raise CardError(f"{source}: uav_steps must be >= 0, got {card['uav_steps']}")
    if not all(isinstance(c, str) for c in card["obs_channels"]):
        raise CardError(f"{source}: obs_channels must be a list of channel names")
    scenario = card["scenario"]
    for key in ("preset", "n_uavs", "charge_kj", "config"):
        if key not in scenario:
            raise CardError(f"{source}: scenario is missing {key!r}")
    if not isinstance(scenario["config"], dict):
        raise CardError(f"{source}: scenario.config must be a mapping of ScenarioConfig fields")
    _decode(card["policy_kwargs"], "policy_kwargs")
    _space_of(card)
    return card


# ---------------------------------------------------------------------- cards
def _card_path(path: str | Path) -> Path:
    path = Path(path)
    return path if path.suffix == ".json" else path.with_suffix(".json")


def write_card(path: str | Path, card: dict[str, Any]) -> Path:
    """Validate ``card`` and write it (plain JSON, atomically) to ``path`` (``.json``; given
    the ``.zip``, the card goes beside it). Returns the card's path.

    When the zip is already beside it, the card records its weights by content
    (``weights_sha256``, :func:`weights_sha256`), so :func:`load_policy` can tell a zip that
    is not the card's."""

    card = {"card_version": CARD_VERSION, **card}
    zip_path = _card_path(path).with_suffix(".zip")
    if zip_path.is_file():
        card["weights_sha256"] = weights_sha256(read_weights(zip_path))
    card = _encode(card, "card")
    validate_card(card)
    return atomic_write_json(_card_path(path), card)


def read_card(path: str | Path) -> dict[str, Any]:
    """Read and validate a card (``.json``, or the ``.zip`` it sits beside).

    :raises CardError: missing file, not JSON, a missing/unknown/mistyped field, a policy
        class outside :data:`POLICY_CLASSES`.
    """
    path = _card_path(path)
    if not path.is_file():
        raise CardError(f"card: no such file {str(path)!r} (a shipped policy is <name>.zip "
                        "plus its card <name>.json)")
    if path.stat().st_size > _MAX_CARD_BYTES:
        raise CardError(f"card: {path} is larger than {_MAX_CARD_BYTES} bytes")
    try:
        card = json.loads(path.read_text(encoding="utf-8"),
                          parse_constant=_no_constant)
    except (UnicodeDecodeError, json.JSONDecodeError) as err:
        raise CardError(f"card: {path} is not valid JSON ({err})") from err
    return validate_card(card, source=f"card {path.name}")


def _no_constant(name: str) -> Any:
    raise CardError(f"card: {name} is not allowed (JSON numbers must be finite)")


def git_commit() -> str | None:
    """The checkout's HEAD commit (cards name the code that made them), or None outside git."""
    try:
        out = subprocess.run(["git", "rev-parse", "HEAD"], capture_output=True, text=True,
                             cwd=Path(__file__).resolve().parent, timeout=10)
    except (OSError, subprocess.SubprocessError):
        return None
    if out.returncode != 0:
        return None
    return out.stdout.strip() or None


def _algo_name(model: Any) -> str:
    try:
        return algo_name(model)
    except ValueError as err:
        raise CardError(str(err)) from err


def card_for(model: Any, config: ScenarioConfig, *, preset: str | None,
             command: str | Sequence[str], deterministic: bool = True,
             wall_time_s: float | None = None, coverage: dict[str, Any] | None = None,
             baselines: dict[str, Any] | None = None, warm_start: str | None = None,
             commit: str | None = None, coverage_by_n_uavs: list[Any] | None = None,
             algo: str | None = None, action_masks: bool = True,
             train_n_uavs: Sequence[int] | None = None) -> dict[str, Any]:
    """The card of a trained model (pass it to :func:`write_card`).

    :param model: the trained SB3 model (``A2CLSTM``, ``RecurrentPPO`` or ``DRQN``).
    :param config: the scenario it was trained on.
    :param preset: the preset name the scenario came from (None for a YAML/hand-made one).
    :param command: the command that trained it.
    :param deterministic: how :func:`load_policy` should act (greedy or sampled).
    :param wall_time_s: training wall time.
    :param coverage: ``{mean, ci95, seeds}`` of its evaluation.
    :param baselines: ``{epg: {...}, greedy: {...}}`` on the same seeds.
    :param warm_start: the policy it was warm-started from, if any.
    :param commit: the project commit; default: ``git rev-parse HEAD`` (None outside git).
    :param coverage_by_n_uavs: optional per-U evaluation rows.
    :param algo: the algorithm name; default: from the model's class.
    :param action_masks: whether :func:`load_policy` applies masks (when the policy takes them).
    :param train_n_uavs: the swarm sizes of its training fields when they were mixed (the
        scenario's ``n_uavs`` is then only the base configuration's).
    """
    policy = model.policy
    space = model.observation_space
    card = {
        "algo": algo if algo is not None else _algo_name(model),
        "policy_class": _class_path(type(policy)),
        "policy_kwargs": _encode(dict(model.policy_kwargs), "policy_kwargs"),
        "observation_space": {"shape": [int(n) for n in space.shape],
                              "low": _bound(space.low), "high": _bound(space.high),
                              "dtype": str(space.dtype)},
        "action_space": {"n": int(model.action_space.n)},
        "obs_channels": list(obs_channel_names(config)),
        "scenario": {"preset": preset, "n_uavs": config.n_uavs, "charge_kj": config.charge_kj,
                     "config": config.to_dict()},
        "warm_start": warm_start,
        "deterministic": bool(deterministic),
        "action_masks": bool(action_masks),
        "command": command if isinstance(command, str) else list(command),
        "uav_steps": int(model.num_timesteps),
        "wall_time_s": None if wall_time_s is None else float(wall_time_s),
        "commit": commit if commit is not None else git_commit(),
        "coverage": coverage,
        "baselines": baselines,
    }
    if coverage_by_n_uavs is not None:
        card["coverage_by_n_uavs"] = coverage_by_n_uavs
    if train_n_uavs:
        card["train_n_uavs"] = [int(u) for u in train_n_uavs]
    card = _encode(card, "card")
    return validate_card({"card_version": CARD_VERSION, **card})


def _bound(arr: np.ndarray) -> float | list[Any]:
    arr = np.asarray(arr, dtype=np.float64)
    return float(arr.flat[0]) if arr.size and (arr == arr.flat[0]).all() else arr.tolist()


# ---------------------------------------------------------------------- compatibility
def scenario_spaces(config: ScenarioConfig) -> tuple[tuple[int, ...], int, tuple[str, ...]]:
    """``(observation shape, number of actions, channel names)`` the scenario's env has."""

    w = geometry_for(config).window
    names = obs_channel_names(config)
    return (len(names), w, w), N_ACTIONS, names


def card_observation_options(card: dict[str, Any]) -> dict[str, Any]:
    """What the card's policy observes: its training scenario's value of every observation
    option (:data:`uavsb3.core.config.OBSERVATION_OPTIONS`, e.g. ``obs_own_action``), the
    :class:`ScenarioConfig` default for one its ``scenario.config`` does not set (a card
    written before that option existed was trained without it)."""
    scenario = card.get("scenario")
    trained = (scenario.get("config") or {}) if isinstance(scenario, dict) else {}
    defaults = observation_options(ScenarioConfig())
    return {name: trained.get(name, default) for name, default in defaults.items()}


def with_card_observation(card: dict[str, Any], config: ScenarioConfig) -> ScenarioConfig:
    """``config`` with the observation options of the policy's training scenario
    (:func:`card_observation_options`): they change what a UAV observes, not the field, the
    rules or any metric, so a policy evaluated this way plays the same fields as every other
    method. :func:`uavsb3.evaluate` does this itself for a :func:`load_policy` scheduler."""
    changed = {k: v for k, v in card_observation_options(card).items()
               if getattr(config, k) != v}
    return config.replace(**changed) if changed else config


def with_card_window(card: dict[str, Any], config: ScenarioConfig) -> ScenarioConfig:
    """``config`` with the observation window (``obs_radius_m``) the card's policy was trained
    with, where its ``scenario.config`` sets one. The window changes only what a UAV sees,
    never the field or the rules, so a wide-window clone still plays the same fields as every
    other method (the observation-window probe, research/LOG.md). It is not an observation option
    (:data:`~uavsb3.core.config.OBSERVATION_OPTIONS`) because it sets the observation's
    shape: :func:`load_policy` refuses a card whose window differs from ``config``'s."""
    radius = (_card_scenario(card).get("config") or {}).get("obs_radius_m")
    if radius is None or radius == config.obs_radius_m:
        return config
    return config.replace(obs_radius_m=radius)


def check_compatible(card: dict[str, Any], config: ScenarioConfig | None = None) -> None:
    """Refuse a card whose channel layout is not this project's, or whose spaces are not the
    scenario's (when ``config`` is given). :raises CardError: naming the difference."""
    problems = []
    # This project's layouts: the channels of docs/obs.md §7, optionally the own-last-action ones.
    layouts = [list(OBS_CHANNELS + own + last) for own in ((), OWN_ACTION_CHANNEL_NAMES)
               for last in ((), LAST_ACTION_CHANNEL_NAMES)]
    # ... and the one the card's own observation options give (e.g. with obs_intents).
    own_layout = list(obs_channel_names(ScenarioConfig().replace(
        **card_observation_options(card))))
    if own_layout not in layouts:
        layouts.append(own_layout)
    if config is not None:
        layouts = [list(obs_channel_names(config))]
    if list(card["obs_channels"]) not in layouts:
        problems.append(f"channel layout: the card's obs_channels {card['obs_channels']} != "
                        f"the environment's {' or '.join(map(str, layouts))}")
    if config is not None:
        shape, n, _ = scenario_spaces(config)
        card_shape = tuple(card["observation_space"]["shape"])
        if card_shape != shape:
            problems.append(f"observation space: the card's shape {card_shape} != the "
                            f"scenario's {shape} (channels, window, window; the window follows "
                            f"obs_radius_m / cell_m)")
        if card["action_space"]["n"] != n:
            problems.append(f"action space: the card's Discrete({card['action_space']['n']}) "
                            f"!= the scenario's Discrete({n})")
    if problems:
        raise CardError("policy does not fit: " + "; ".join(problems))


# ---------------------------------------------------------------------- loading
# ------------------------------------------------------------------------- shipped policies
#: U at which the shipped policies are trained.
TRAIN_UAVS = 12


def _norm_algo(name: Any) -> str:
    return str(name).lower().replace("-", "_").replace("a2clstm", "a2c_lstm")


def policy_misfit(card: dict[str, Any], config: ScenarioConfig) -> str | None:
    """Why a policy with this card cannot run on ``config`` (None when it fits): observation
    space, action space or channel layout (:func:`uavsb3.schedulers.card.check_compatible`)."""
    try:
        check_compatible(card, config)
    except ValueError as err:
        return str(err)
    return None


def _card_scenario(card: dict[str, Any]) -> dict[str, Any]:
    scen = card.get("scenario")
    return scen if isinstance(scen, dict) else {}


def _demand_kind(value: Any) -> str:
    return value if isinstance(value, str) else "array"


def card_preset_config(card: dict[str, Any]) -> ScenarioConfig:
    """The card's preset at its U and k (``scenario.preset``, ``n_uavs``, ``charge_kj``):
    the scenario its coverage is reported on, the fields rebuilt from the preset."""
    scen = _card_scenario(card)
    try:
        return ScenarioConfig.preset(scen["preset"], n_uavs=scen["n_uavs"],
                                     charge_kj=scen["charge_kj"])
    except KeyError as err:
        raise CardError(f"card: scenario.{err.args[0]} is missing (expected the preset, "
                        "n_uavs and charge_kj the policy was shipped at)") from None


def card_train_uavs(card: dict[str, Any]) -> tuple[int, ...] | None:
    """The swarm sizes of a mixed-U policy's training fields (the card's ``train_n_uavs``,
    sorted); None for a policy trained at one U (its ``scenario.n_uavs``) or a malformed key."""
    sizes = card.get("train_n_uavs")
    if not isinstance(sizes, list) or not sizes or not all(
            isinstance(u, int) and not isinstance(u, bool) and u > 0 for u in sizes):
        return None
    return tuple(sorted(set(sizes)))


def policy_name_fits(stem: str, prefix: str, preset: Any) -> bool:
    """Whether a policy's file name is ``<prefix>-<preset>…`` (``-`` or ``_`` between, the
    preset the card's ``scenario.preset``), so ``a2c_lstm-scratch-paper-uniform-…`` is not
    an ``a2c_lstm`` policy; a card without a preset needs only ``<prefix>-``."""
    for sep in "-_":
        head = f"{prefix}{sep}"
        if not stem.startswith(head):
            continue
        if not isinstance(preset, str):
            return True
        rest = stem[len(head):]
        if rest == preset or (rest.startswith(preset) and rest[len(preset)] in "-_"):
            return True
    return False


def _preference(card: dict[str, Any], n_uavs: int) -> int:
    """0: a card trained at ``n_uavs`` only (the specialist of that swarm size); 1: a mixed-U
    card whose ``train_n_uavs`` range covers ``n_uavs``; 2: a card trained at U =
    :data:`TRAIN_UAVS` only; 3: any other."""
    sizes = card_train_uavs(card)
    if sizes is not None:
        return 1 if sizes[0] <= n_uavs <= sizes[-1] else 3
    trained_at = _card_scenario(card).get("n_uavs")
    return 0 if trained_at == n_uavs else 2 if trained_at == TRAIN_UAVS else 3


def _card_matches(card: dict[str, Any], config: ScenarioConfig, preset: str | None) -> bool:
    """The card's k is the config's, its preset ``preset`` (when given; else its demand kind
    the config's), and the policy fits the scenario."""
    scen = _card_scenario(card)
    k = scen.get("charge_kj", (scen.get("config") or {}).get("charge_kj"))
    if k is None or not math.isclose(float(k), config.charge_kj):
        return False
    if preset is not None:
        if scen.get("preset") != preset:
            return False
    else:
        demand = (scen.get("config") or {}).get("demand")
        if demand is None or _demand_kind(demand) != _demand_kind(config.demand):
            return False
    return policy_misfit(card, with_card_observation(card, config)) is None


def find_policy(algo: str, config: ScenarioConfig, policies_dir: str | Path = "policies",
                preset: str | None = None, *, prefix: str | None = None) -> Path | None:
    """The shipped ``.zip`` of ``algo`` for ``config``'s demand kind (or ``preset``), k and U.

    Only the cards at the top of ``policies_dir`` count (``policies/compared/`` and other
    subfolders are never searched). A card matches when its ``algo`` is ``algo``, its file
    name is ``<prefix>-<its preset>…`` (when ``prefix`` is given: a family's file-name
    prefix, so ``a2c_lstm-scratch-…`` is no ``a2c_lstm`` policy), its ``scenario.charge_kj``
    is the config's, its ``scenario.preset`` is ``preset`` (when given; else its demand kind
    equals the config's) and the policy fits the scenario (:func:`policy_misfit`). Among
    matches: first a card trained at ``config.n_uavs`` only (the specialist), then a mixed-U
    card whose ``train_n_uavs`` range (min to max) covers ``config.n_uavs``, then one trained
    at U = 12 only, then any other; ties by file name.
    None when nothing matches.

    :param algo: the cards' ``algo``.
    :param config: the scenario (its k, U and demand kind).
    :param policies_dir: the folder of ``<name>.zip`` + ``<name>.json``.
    :param preset: the cards' ``scenario.preset`` (None: match the demand kind).
    :param prefix: the file-name prefix (None: any name).
    """
    folder = Path(policies_dir)
    if not folder.is_dir():
        return None
    want = _norm_algo(algo)
    found: list[tuple[int, str, Path]] = []
    for card_path in sorted(folder.glob("*.json")):
        zip_path = card_path.with_suffix(".zip")
        if not zip_path.is_file():
            continue
        try:
            card = read_card(zip_path)
        except ValueError:
            continue
        if _norm_algo(card.get("algo")) != want:
            continue
        if prefix is not None and not policy_name_fits(
                card_path.stem, prefix, _card_scenario(card).get("preset")):
            continue
        if _card_matches(card, config, preset):
            found.append((_preference(card, config.n_uavs), zip_path.name, zip_path))
    return min(found)[2] if found else None


def load_shipped(path: str | Path, config: ScenarioConfig | None = None) -> Any:
    """Load a shipped policy as a :class:`~uavsb3.schedulers.Scheduler` through its card
    (:func:`uavsb3.schedulers.card.load_policy`: weights only, nothing unpickled).

    :raises ValueError: naming the reason when the files are bad or the policy does not fit
        ``config``.
    """
    return load_policy(path, config)


def _files(path: str | Path) -> tuple[Path, Path]:
    path = Path(path)
    stem = path.with_suffix("") if path.suffix in (".zip", ".json") else path
    # with_name, not with_suffix: a name such as "drqn-paper-uniform-U12-k0.5" keeps its ".5".
    return stem.with_name(f"{stem.name}.zip"), stem.with_name(f"{stem.name}.json")


def weights_sha256(state: dict[str, Any]) -> str:
    """The SHA-256 of a ``state_dict``'s tensors (names, dtypes, shapes and bytes, in name
    order): the same weights give the same digest whichever zip they were saved in (a zip's
    own bytes change with its timestamps and torch's serialisation id)."""
    import hashlib

    import torch as th

    digest = hashlib.sha256()
    for key in sorted(state):
        tensor = state[key].detach().cpu().contiguous()
        digest.update(f"{key}|{tensor.dtype}|{tuple(tensor.shape)}|".encode())
        if tensor.dtype == th.bfloat16:  # numpy has no bfloat16: hash its bits
            tensor = tensor.view(th.int16)
        digest.update(tensor.numpy().tobytes())
    return digest.hexdigest()


def read_weights(zip_path: str | Path) -> dict[str, Any]:
    """The policy ``state_dict`` of an SB3 zip: only ``policy.pth``, only through
    ``torch.load(weights_only=True)``; ``data`` and every other member are never read.

    :raises CardError: not a zip, no ``policy.pth``, too large, or anything but tensors.
    """
    import pickle

    import torch as th

    zip_path = Path(zip_path)
    if not zip_path.is_file():
        raise CardError(f"policy: no such file {str(zip_path)!r}")
    try:
        with zipfile.ZipFile(zip_path) as zf:
            try:
                info = zf.getinfo(WEIGHTS_MEMBER)
            except KeyError:
                raise CardError(f"policy: {zip_path.name} has no {WEIGHTS_MEMBER!r} member: "
                                f"not an SB3 save, or a truncated one (members found: "
                                f"{zf.namelist()[:5]})") from None
            if info.file_size > _MAX_WEIGHTS_BYTES:
                raise CardError(f"policy: {zip_path.name}/{WEIGHTS_MEMBER} is "
                                f"{info.file_size} bytes (limit {_MAX_WEIGHTS_BYTES})")
            raw = zf.read(info)
    except (zipfile.BadZipFile, zipfile.LargeZipFile, EOFError, OSError) as err:
        raise CardError(f"policy: {zip_path.name} is not a readable zip ({err})") from err
    try:
        with warnings.catch_warnings():  # torch warns about pickle protocols it then refuses
            warnings.simplefilter("ignore", UserWarning)
            state = th.load(io.BytesIO(raw), map_location="cpu", weights_only=True)
    except (pickle.UnpicklingError, RuntimeError, EOFError, ValueError, TypeError,
            AttributeError, ImportError, KeyError, IndexError) as err:
        first = str(err).strip().splitlines()[0] if str(err).strip() else type(err).__name__
        raise CardError(f"policy: {zip_path.name}/{WEIGHTS_MEMBER} refused: not a plain "
                        f"tensor state_dict under torch.load(weights_only=True) ({first:.200})"
                        ) from None
    if not isinstance(state, dict) or not all(
            isinstance(k, str) and isinstance(v, th.Tensor) for k, v in state.items()):
        raise CardError(f"policy: {zip_path.name}/{WEIGHTS_MEMBER} is not a state_dict "
                        "(a mapping of parameter names to tensors)")
    return state


def build_policy(card: dict[str, Any], state_dict: dict[str, Any] | None = None) -> Any:
    """The policy the card describes (allow-listed class, card kwargs and spaces), with
    ``state_dict`` loaded strictly when given. :raises CardError: on a mismatch."""
    import torch as th

    obs_space, act_space = _space_of(card)
    cls = _import(card["policy_class"])
    kwargs = _decode(card["policy_kwargs"], "policy_kwargs")
    try:
        policy = cls(obs_space, act_space, lambda _: 0.0, **kwargs)
    except (TypeError, ValueError) as err:
        raise CardError(f"policy_kwargs: {cls.__name__} cannot be built from the card's "
                        f"policy_kwargs {card['policy_kwargs']} ({err})") from err
    if state_dict is not None:
        own = policy.state_dict()
        missing = sorted(set(own) - set(state_dict))
        unexpected = sorted(set(state_dict) - set(own))
        if missing or unexpected:
            raise CardError(f"policy.pth does not match the card's {cls.__name__}: missing "
                            f"{missing[:5]}{' ...' if len(missing) > 5 else ''}, unexpected "
                            f"{unexpected[:5]}{' ...' if len(unexpected) > 5 else ''}")
        for key, value in state_dict.items():
            if tuple(value.shape) != tuple(own[key].shape):
                raise CardError(f"policy.pth: {key} has shape {tuple(value.shape)}, the card's "
                                f"{cls.__name__} expects {tuple(own[key].shape)} (policy_kwargs "
                                "do not match the weights)")
        policy.load_state_dict(state_dict, strict=True)
    policy.set_training_mode(False)
    return policy.to(th.device("cpu"))


def load_policy(path: str | Path, config: ScenarioConfig | None = None, *,
                deterministic: bool | None = None) -> CardPolicyScheduler:
    """A shipped policy as a :class:`Scheduler`, without unpickling anything.

    :param path: ``<name>.zip``, ``<name>.json`` or ``<name>``; both files must exist.
    :param config: the scenario to act in; when given, a policy that does not fit it (action
        space, observation window, channel layout), observed with the card's observation
        options, is refused, naming the difference (checked again at every
        ``reset(config=...)``).
    :param deterministic: override the card's ``deterministic``.
    :raises CardError: (a ``ValueError``) for a missing, malformed or unsafe file, or a policy
        that does not fit the scenario.

    The scheduler declares what the policy observes (``observation_options()``: the card's
    :func:`card_observation_options`), so ``evaluate(load_policy(path), config, seeds)``
    needs no observation flag: :func:`uavsb3.evaluate` builds the simulator with them.
    Code that runs its own simulator builds it from
    :func:`uavsb3.schedulers.base.observed_config` ``(scheduler, config)``.
    """
    zip_path, card_path = _files(path)
    card = read_card(card_path)
    check_compatible(card, None if config is None else with_card_observation(card, config))
    state = read_weights(zip_path)
    digest = weights_sha256(state)
    if card.get("weights_sha256") not in (None, digest):
        raise CardError(f"policy: {zip_path.name} holds weights {digest[:12]}..., its card "
                        f"{card_path.name} names {card['weights_sha256'][:12]}...: the zip and "
                        "the card come from different builds")
    policy = build_policy(card, state)
    det = card["deterministic"] if deterministic is None else bool(deterministic)
    scheduler = CardPolicyScheduler(policy, card, deterministic=det,
                                    use_masks=card.get("action_masks", True),
                                    name=zip_path.stem)
    scheduler.weights_sha256 = digest
    return scheduler


class CardPolicyScheduler(PolicyScheduler):
    """A card-loaded policy as a :class:`~uavsb3.schedulers.base.Scheduler`: a
    :class:`~uavsb3.schedulers.policy.PolicyScheduler` (parameter sharing, masks, argmax or
    sampling from a generator seeded from the evaluation seeds, so a sampled evaluation gives
    the same numbers for the same seeds) that also knows its card: it declares what the policy
    observes and refuses a scenario the policy does not fit.

    :param policy: the rebuilt SB3 policy.
    :param card: its card.
    :param deterministic: greedy (True) or sampled actions.
    :param use_masks: apply ``full_state.action_masks()`` (docs/obs.md §8).
    :param name: shown in evaluation tables.
    :param seed: seed of the sampling generator (combined with each reset's seeds).
    """

    def __init__(self, policy: Any, card: dict[str, Any], deterministic: bool = True,
                 use_masks: bool = True, name: str = "policy", seed: int = 0):
        if is_q_policy(policy) and not deterministic:
            raise CardError("deterministic: a DRQN policy acts greedily; its card must say "
                            "deterministic: true")
        # Masks go only to a policy trained to take them (its predict has action_masks).
        predict = policy.predict_with_state if is_q_policy(policy) else policy.predict
        use_masks = bool(use_masks) and accepts_action_masks(predict)
        super().__init__(policy, deterministic=deterministic, use_masks=use_masks, seed=seed)
        self.card = card
        self.name = name
        #: the weights by content (:func:`weights_sha256`; set by :func:`load_policy`)
        self.weights_sha256: str | None = card.get("weights_sha256")
        self._shape = tuple(card["observation_space"]["shape"])

    @property
    def version(self) -> str:
        """``<name>@<first 12 hex digits of weights_sha256>``: which weights this is."""
        return f"{self.name}@{(self.weights_sha256 or 'unknown')[:12]}"

    @property
    def masked(self) -> bool:
        """Whether the policy acts on the action masks (it takes them and the card says so)."""
        return self.use_masks

    def observation_options(self) -> dict[str, Any]:
        """The observation options the policy was trained with (its card's), for
        :func:`uavsb3.evaluate` (:func:`~uavsb3.schedulers.base.observed_config`)."""
        return card_observation_options(self.card)

    def reset(self, n_envs: int, seeds: Sequence[int | None] | None = None,
              config: ScenarioConfig | None = None) -> None:
        if config is not None:
            try:
                check_compatible(self.card, config)
            except CardError as err:
                if policy_misfit(self.card, observed_config(self, config)) is None:
                    raise CardError(f"{err}; the policy observes {self.observation_options()}: "
                                    "build the simulator from observed_config(scheduler, "
                                    "config) (uavsb3.evaluate does)") from None
                raise
        super().reset(n_envs, seeds, config)

    def act(self, obs: np.ndarray, full_state: UAVSim | None = None) -> np.ndarray:
        obs = check_obs(obs)
        if tuple(obs.shape[2:]) != self._shape:
            raise CardError(f"obs: the policy's observation shape is {self._shape}, got "
                            f"{tuple(obs.shape[2:])}")
        if self.use_masks and full_state is None:
            raise CardError("full_state: needed for the action masks of a masked policy")
        return super().act(obs, full_state)

    def __repr__(self) -> str:
        return (f"CardPolicyScheduler({self.version}: {self.card['algo']}, "
                f"deterministic={self.deterministic}, masks={self.masked})")
