"""RLlib face of the swarm: the registered PettingZoo env under ``ParallelPettingZooEnv`` and PPO
with one shared policy for every UAV (docs/marl_libraries.md, "RLlib").

RLlib lives in its own extra and venv: ``ray[rllib]`` pins Gymnasium (2.61: ``gymnasium==1.2.2``)
below the project's 1.4, so ``make install-rllib`` builds ``.venv-rllib`` with
``pip install -e '.[test,rllib]'``. This module imports without Ray (the observation wrapper
needs only PettingZoo); :func:`register_rllib_env` and :func:`ppo_config` import Ray when called
and name the extra when it is missing.

What RLlib sees of an agent (:class:`RLlibObsWrapper`):

- ``mask=True`` (the default): a ``Dict`` observation ``{"action_mask": Box(0, 1, (11,)),
  "observations": Box(0, 1, (C*W*W,))}``, the mask being the env's ``infos[agent]["action_mask"]``
  (docs/obs.md §8) as float32. :func:`ppo_config` then builds the shared policy from RLlib's
  ``ActionMaskingTorchRLModule``, which adds ``log(mask)`` (clamped at RLlib's ``FLOAT_MIN``) to
  the logits: the policy samples only valid actions, and PPO's ratios are over the masked
  distribution.
- ``mask=False``: the flat observation alone and RLlib's default PPO module; the policy may
  pick a masked action, and the env plays it as it plays any action: a SERVE or FLY without
  energy earns ``rewards.no_energy``, a CHARGE with no free slot ``rewards.charge_fail``, a FLY
  off the field ``rewards.off_grid`` and stays put (docs/model.md). Nothing crashes.

The observation is flattened because RLlib's default catalog reads a 3-D ``Box`` as a
channels-last image (ours is ``(C, W, W)``, channels first) and has no CNN preset for a 9 × 9
window; an MLP over the flat vector needs no conv config. ``observations.reshape(C, W, W)``
gives the env's own observation back.

RLlib's multi-agent env check (``check_multiagent_environments``) has failed on PettingZoo
envs wrapped by ``ParallelPettingZooEnv`` (ray-project/ray#39453, #46472), so
:func:`ppo_config` turns it off by default (``disable_env_checking=True``, the switch that
ray-project/ray#47271 made the env runner honour); on ray 2.61 it passes on this env, which
``tests/test_rllib.py`` checks by calling it directly, and ``check_env=True`` turns it back on.

From the shell (in ``.venv-rllib``), one JSON line per PPO iteration, then the totals::

    python -m uavsb3.integrations.rllib --iterations 1                  # sampling in-process
    python -m uavsb3.integrations.rllib --num-env-runners 2 --iterations 20   # 2 workers
"""

from __future__ import annotations

import argparse
import json
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pettingzoo
from gymnasium import spaces
from pettingzoo import ParallelEnv

from uavsb3.integrations.registration import ENV_IDS, env_id

__all__ = ["SHARED_POLICY", "RLlibObsWrapper", "main", "ppo_config", "register_rllib_env",
           "rllib_env_name", "rllib_parallel_env", "train"]

#: The one policy (RLModule id) every UAV maps to: parameter sharing.
SHARED_POLICY = "shared"

_EXTRA_HINT = ("uavsb3.integrations.rllib needs RLlib, the package's `rllib` extra, in a venv "
               "of its own (it pins gymnasium 1.2.2): `make install-rllib`, or pip install -e "
               "'.[rllib]' torch==2.13.0 in a fresh venv")


def _require_rllib() -> None:
    """Import RLlib or raise an ImportError that names the extra."""
    try:
        import ray.rllib  # noqa: F401
    except ImportError as err:
        raise ImportError(f"{_EXTRA_HINT} ({err})") from err


class RLlibObsWrapper(ParallelEnv):
    """A ``ParallelEnv`` over the swarm with RLlib-friendly observations (module docstring).

    Rewards, terminations, truncations and infos are the env's own (the infos still carry
    ``action_mask``); ``state()`` is the env's global state.
    """

    def __init__(self, env: ParallelEnv, mask: bool = True):
        """:param env: a swarm ``ParallelEnv`` (e.g. ``pettingzoo.make("parallel", id)``).
        :param mask: put the action mask into the observation (``Dict``) or not (flat ``Box``).
        """
        if not isinstance(mask, bool):
            raise ValueError(f"mask: expected True or False, got {mask!r}")
        self.env = env
        self.mask = mask
        self.possible_agents = list(env.possible_agents)
        self.agents: list[str] = []
        self.metadata = env.metadata
        self.render_mode = getattr(env, "render_mode", None)
        inner = env.observation_space(self.possible_agents[0])
        self._obs_shape = inner.shape
        flat = spaces.Box(0.0, 1.0, (int(np.prod(inner.shape)),), np.float32)
        n_actions = env.action_space(self.possible_agents[0]).n
        self._obs_space: spaces.Space = (
            spaces.Dict({"action_mask": spaces.Box(0.0, 1.0, (n_actions,), np.float32),
                         "observations": flat}) if mask else flat)
        self.state_space = getattr(env, "state_space", None)

    def observation_space(self, agent: str) -> spaces.Space:
        return self._obs_space

    def action_space(self, agent: str) -> spaces.Discrete:
        return self.env.action_space(agent)

    def reset(self, seed: int | None = None, options: dict | None = None):
        obs, infos = self.env.reset(seed=seed, options=options)
        self.agents = list(self.env.agents)
        return self._convert(obs, infos), infos

    def step(self, actions: dict[str, Any]):
        obs, rewards, terms, truncs, infos = self.env.step(actions)
        self.agents = list(self.env.agents)
        return self._convert(obs, infos), rewards, terms, truncs, infos

    def _convert(self, obs: dict[str, np.ndarray], infos: dict[str, dict]) -> dict[str, Any]:
        flat = {a: np.asarray(o, dtype=np.float32).reshape(-1) for a, o in obs.items()}
        if not self.mask:
            return flat
        return {a: {"action_mask": infos[a]["action_mask"].astype(np.float32),
                    "observations": flat[a]} for a in flat}

    def state(self) -> np.ndarray:
        return self.env.state()

    def render(self):
        return self.env.render()

    def close(self) -> None:
        self.env.close()


def rllib_parallel_env(preset: str = "paper-uniform", mask: bool = True,
                       **fields: Any) -> RLlibObsWrapper:
    """The registered env of a preset, wrapped for RLlib (no Ray needed).

    :param preset: a key of :data:`uavsb3.PRESETS` (the id ``uavsb3/<preset>-v0``).
    :param mask: see :class:`RLlibObsWrapper`.
    :param fields: :class:`~uavsb3.ScenarioConfig` fields (``n_uavs``, ``horizon``, ...).
    """
    return RLlibObsWrapper(pettingzoo.make("parallel", env_id(preset), **fields), mask=mask)


def rllib_env_name(preset: str = "paper-uniform", mask: bool = True) -> str:
    """The name :func:`register_rllib_env` registers: ``uavsb3_<preset>`` (+ ``_nomask``).

    :param preset: a key of :data:`uavsb3.PRESETS`.
    :param mask: whether the observation carries the action mask.
    """
    env_id(preset)  # refuses a name that is not a preset
    return f"uavsb3_{preset}" + ("" if mask else "_nomask")


def register_rllib_env(preset: str = "paper-uniform", mask: bool = True) -> str:
    """Register the preset's env with Tune (``ray.tune.registry.register_env``).

    The creator builds ``ParallelPettingZooEnv(rllib_parallel_env(preset, mask, **env_config))``:
    RLlib's ``env_config`` carries the scenario fields, so one name serves every ``n_uavs``.

    :param preset: a key of :data:`uavsb3.PRESETS`.
    :param mask: see :class:`RLlibObsWrapper`.
    :return: the registered name (:func:`rllib_env_name`), to pass to ``config.environment``.
    """
    name = rllib_env_name(preset, mask)
    _require_rllib()
    from ray.rllib.env.wrappers.pettingzoo_env import ParallelPettingZooEnv
    from ray.tune.registry import register_env

    def creator(env_config: dict) -> ParallelPettingZooEnv:
        # EnvContext is a dict plus worker_index etc.: only its keys are scenario fields.
        return ParallelPettingZooEnv(rllib_parallel_env(preset, mask, **dict(env_config)))

    register_env(name, creator)
    return name


def _to_shared(agent_id: str, *args: Any, **kwargs: Any) -> str:
    """RLlib's policy mapping: every UAV acts with the one shared policy."""
    return SHARED_POLICY


def _positive_int(name: str, value: Any, minimum: int = 1) -> int:
    if isinstance(value, bool) or not isinstance(value, int | np.integer) or value < minimum:
        raise ValueError(f"{name}: expected an integer >= {minimum}, got {value!r}")
    return int(value)


def ppo_config(preset: str = "paper-uniform", *, n_uavs: int = 4, horizon: int = 50,
               mask: bool = True, num_env_runners: int = 0, train_batch_size: int = 400,
               minibatch_size: int = 100, num_epochs: int = 2, lr: float = 3e-4,
               hidden: tuple[int, ...] = (64, 64), seed: int | None = 0,
               check_env: bool = False, **fields: Any):
    """A ``PPOConfig`` (RLlib's new API stack) with ONE policy shared by every UAV.

    :param preset: a key of :data:`uavsb3.PRESETS`; the env is registered by this call.
    :param n_uavs: UAVs (agents) per field; ``horizon``: slots per episode.
    :param mask: mask the logits with the env's action mask (``ActionMaskingTorchRLModule``).
    :param num_env_runners: sampling workers; 0 samples in the driver process.
    :param train_batch_size: env steps (slots) per PPO iteration
        (``train_batch_size_per_learner``); the batch holds ``n_uavs`` times as many agent
        steps, all of them the shared policy's.
    :param minibatch_size: agent steps per SGD minibatch (RLlib slices the shared module's
        rows), at most ``train_batch_size`` (RLlib refuses more); ``num_epochs``: passes over
        the batch.
    :param lr: Adam's learning rate; ``hidden``: the MLP's hidden sizes (policy and value).
    :param seed: RLlib's seed (``config.debugging(seed=...)``), None for none.
    :param check_env: run RLlib's multi-agent env check when the env runners build the env.
    :param fields: other :class:`~uavsb3.ScenarioConfig` fields (e.g. ``charge_kj=2.0``).
    :raises ValueError: naming a bad argument.
    """
    if preset not in ENV_IDS.values():
        raise ValueError(f"preset: expected one of {sorted(ENV_IDS.values())}, got {preset!r}")
    n_uavs = _positive_int("n_uavs", n_uavs)
    horizon = _positive_int("horizon", horizon)
    num_env_runners = _positive_int("num_env_runners", num_env_runners, minimum=0)
    train_batch_size = _positive_int("train_batch_size", train_batch_size)
    minibatch_size = _positive_int("minibatch_size", minibatch_size)
    num_epochs = _positive_int("num_epochs", num_epochs)
    if minibatch_size > train_batch_size:  # RLlib's own rule (its config validation)
        raise ValueError(f"minibatch_size: expected at most train_batch_size "
                         f"({train_batch_size}), got {minibatch_size}")
    if not (isinstance(lr, int | float) and lr > 0):
        raise ValueError(f"lr: expected a positive number, got {lr!r}")
    hidden = tuple(_positive_int("hidden", h) for h in hidden)
    env_config = {"n_uavs": n_uavs, "horizon": horizon, **fields}
    rllib_parallel_env(preset, mask, **env_config)  # a bad field fails here, not in a worker
    name = register_rllib_env(preset, mask)
    return _build_ppo_config(name, env_config, mask, num_env_runners, train_batch_size,
                             minibatch_size, num_epochs, float(lr), hidden, seed, check_env)


def _build_ppo_config(name: str, env_config: dict, mask: bool, num_env_runners: int,
                      train_batch_size: int, minibatch_size: int, num_epochs: int, lr: float,
                      hidden: tuple[int, ...], seed: int | None, check_env: bool):
    """The PPOConfig of :func:`ppo_config` from validated arguments."""
    from ray.rllib.algorithms.ppo import PPOConfig
    from ray.rllib.core.rl_module.default_model_config import DefaultModelConfig
    from ray.rllib.core.rl_module.multi_rl_module import MultiRLModuleSpec
    from ray.rllib.core.rl_module.rl_module import RLModuleSpec

    module = RLModuleSpec(model_config=DefaultModelConfig(fcnet_hiddens=list(hidden),
                                                          vf_share_layers=False))
    if mask:
        from ray.rllib.examples.rl_modules.classes.action_masking_rlm import (
            ActionMaskingTorchRLModule,
        )

        module.module_class = ActionMaskingTorchRLModule
    config = (
        PPOConfig()
        .environment(name, env_config=env_config, disable_env_checking=not check_env)
        .framework("torch")
        .env_runners(num_env_runners=num_env_runners, num_envs_per_env_runner=1,
                     rollout_fragment_length="auto")
        .multi_agent(policies={SHARED_POLICY}, policy_mapping_fn=_to_shared)
        .rl_module(rl_module_spec=MultiRLModuleSpec(rl_module_specs={SHARED_POLICY: module}))
        .training(train_batch_size_per_learner=train_batch_size, minibatch_size=minibatch_size,
                  num_epochs=num_epochs, lr=lr)
    )
    if seed is not None:
        config = config.debugging(seed=seed)
    return config


# ------------------------------------------------------------------ the command line


def _summary(result: dict, iteration: int, seconds: float) -> dict[str, Any]:
    """One iteration's line: what RLlib sampled so far and how long the iteration took."""
    runners = result["env_runners"]
    return {"iteration": iteration,
            "env_steps": int(runners.get("num_env_steps_sampled_lifetime", 0)),
            "agent_steps": {m: int(n) for m, n in
                            runners.get("num_module_steps_sampled_lifetime", {}).items()},
            "episode_return_mean": runners.get("episode_return_mean"),
            "iter_s": round(seconds, 2)}


def train(config, iterations: int, checkpoint: Path | None = None,
          num_cpus: int | None = None, torch_threads: int | None = 1,
          echo: bool = True) -> list[dict[str, Any]]:
    """Build the algorithm of ``config`` and run ``iterations`` PPO iterations.

    Starts a local Ray (``num_cpus`` CPUs, all by default) unless one is running, and shuts
    down only the one it started.

    :param config: a config from :func:`ppo_config`.
    :param iterations: PPO iterations, >= 1.
    :param checkpoint: a folder to save the algorithm into at the end, or None.
    :param num_cpus: CPUs for the Ray this call starts (each env runner takes one).
    :param torch_threads: ``torch.set_num_threads`` for this process (the learner, and the
        sampler when ``num_env_runners=0``), None to leave torch's default. Ray's env runners
        get one thread each from Ray; on the shared 2-core machine torch's default two threads
        made an in-process iteration several times slower than one (docs/marl_libraries.md).
    :param echo: print each line as JSON when it comes.
    :return: one :func:`_summary` line per iteration, then the totals (``build_s``,
        ``total_s``, ``num_env_runners``, ``env_steps``, ``agent_steps``).
    """
    iterations = _positive_int("iterations", iterations)
    if num_cpus is not None:
        _positive_int("num_cpus", num_cpus)
    if torch_threads is not None:
        _positive_int("torch_threads", torch_threads)
    _require_rllib()
    import ray
    import torch

    if torch_threads is not None:
        torch.set_num_threads(torch_threads)

    started = time.perf_counter()
    owns_ray = not ray.is_initialized()
    if owns_ray:
        ray.init(num_cpus=num_cpus, include_dashboard=False, log_to_driver=False)
    lines: list[dict[str, Any]] = []
    try:
        algo = config.build_algo()
        build_s = time.perf_counter() - started
        try:
            for i in range(1, iterations + 1):
                t = time.perf_counter()
                lines.append(_summary(algo.train(), i, time.perf_counter() - t))
                if echo:
                    print(json.dumps(lines[-1]), flush=True)
            if checkpoint is not None:
                algo.save_to_path(str(Path(checkpoint).resolve()))
        finally:
            algo.stop()
        lines.append({"build_s": round(build_s, 2),
                      "total_s": round(time.perf_counter() - started, 2),
                      "num_env_runners": config.num_env_runners,
                      "env_steps": lines[-1]["env_steps"],
                      "agent_steps": lines[-1]["agent_steps"]})
        if echo:
            print(json.dumps(lines[-1]), flush=True)
    finally:
        if owns_ray:
            ray.shutdown()
    return lines


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        description="PPO with RLlib, one policy shared by every UAV (run it in .venv-rllib)")
    p.add_argument("--preset", default="paper-uniform")
    p.add_argument("--n-uavs", type=int, default=4)
    p.add_argument("--horizon", type=int, default=50)
    p.add_argument("--no-mask", action="store_true",
                   help="leave the action mask out (the env then plays masked actions)")
    p.add_argument("--num-env-runners", type=int, default=0,
                   help="sampling worker processes (0: sample in this process)")
    p.add_argument("--num-cpus", type=int, default=None,
                   help="CPUs Ray may use (default: all); each env runner takes one")
    p.add_argument("--torch-threads", type=int, default=1,
                   help="torch threads of this process (learner; sampler without runners)")
    p.add_argument("--iterations", type=int, default=1)
    p.add_argument("--train-batch-size", type=int, default=400, help="env steps per iteration")
    p.add_argument("--minibatch-size", type=int, default=100, help="agent steps per minibatch")
    p.add_argument("--num-epochs", type=int, default=2)
    p.add_argument("--lr", type=float, default=3e-4)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--checkpoint", type=Path, default=None, help="save the algorithm here")
    return p


def main(argv: Sequence[str] | None = None) -> int:
    """``python -m uavsb3.integrations.rllib [options]`` (``--help`` lists them)."""
    args = _parser().parse_args(argv)
    config = ppo_config(args.preset, n_uavs=args.n_uavs, horizon=args.horizon,
                        mask=not args.no_mask, num_env_runners=args.num_env_runners,
                        train_batch_size=args.train_batch_size,
                        minibatch_size=args.minibatch_size, num_epochs=args.num_epochs,
                        lr=args.lr, seed=args.seed)
    train(config, args.iterations, args.checkpoint, args.num_cpus, args.torch_threads)
    return 0


if __name__ == "__main__":
    # Run the imported module's main, not this __main__ copy: the env creator that Ray ships
    # to the env runners then refers to uavsb3.integrations.rllib by name.
    from uavsb3.integrations.rllib import main as _main

    raise SystemExit(_main())
