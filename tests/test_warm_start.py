"""Warm start (uavsb3.training.warm_start): DAgger data layout, the masked cloning loss, the
PolicyScheduler a student runs as, and the settings checks: a warm-start setting a run would not
read is refused, while every shipped hyperparameter entry and card command passes."""

from __future__ import annotations

import json
import shlex
from pathlib import Path

import numpy as np
import pytest
import torch as th
import yaml
from gymnasium import spaces

import uavsb3
from uavsb3 import ScenarioConfig
from uavsb3.policies import DualEnergyCnnLstmPolicy
from uavsb3.schedulers.policy import PolicyScheduler, sample_actions
from uavsb3.training.imitation import build_student, student_config
from uavsb3.training.run import train
from uavsb3.training.warm_start import (
    FORGET_OFF_BIAS,
    DaggerSettings,
    TeacherData,
    _sample_logits,
    collect,
    dagger,
    dagger_settings,
    idle_dagger_settings,
    memory_off,
    round_parts,
)

CFG = ScenarioConfig.preset("paper-uniform", n_uavs=3, grid=(5, 5), horizon=20, n_stations=2,
                            initial_battery=0.1)


def student(**kw) -> DualEnergyCnnLstmPolicy:
    th.manual_seed(0)
    return DualEnergyCnnLstmPolicy(spaces.Box(0.0, 1.0, (4, 9, 9), np.float32),
                                   spaces.Discrete(11), lambda _: 1e-3, **kw)


def test_collect_chunks_follow_the_uav_trajectories_and_store_the_state_of_each_chunk():
    pol = student()
    data = collect(pol, "greedy", CFG, seeds=[3, 4], beta=1.0, chunk=10)
    assert len(data) == 2 * 2 * 3  # chunks x envs x UAVs
    assert data.obs.shape == (12, 10, 4, 9, 9) and data.labels.shape == (12, 10)
    assert np.all(data.states[:, :, :6] == 0)  # chunk 0 starts every episode from zero
    assert np.any(data.states[:, :, 6:] != 0)
    # The teacher alone (beta = 1) reproduces the teacher's own evaluation.
    ref = uavsb3.evaluate(uavsb3.schedulers.make_scheduler("greedy"), CFG, seeds=[3, 4])
    assert data.coverage == pytest.approx([r.metrics["coverage_ratio"] for r in ref.records])
    # Chunk-major layout: chunk 1 of UAV n (index 6 + n) continues chunk 0 of UAV n.
    battery = data.obs[:, :, 3, 4, 4].astype(np.float64) * CFG.battery_kj
    step = np.abs(battery[6:, 0] - battery[:6, -1])
    assert (step <= max(CFG.charge_kj, CFG.serve_kj, CFG.fly_kj) + 0.5).all()
    assert data.masks.dtype == bool and data.masks[..., 0].all()


def test_dagger_runs_its_rounds_and_cloning_lowers_the_loss():
    pol = student(features_extractor_kwargs=dict(branch_inputs="all"))
    settings = DaggerSettings(rounds=1, n_envs=2, chunk=10, burn_in=2, batch_chunks=4,
                              epochs_first=3, epochs=1, learning_rate=3e-3)
    logs: list[str] = []
    hist = dagger(pol, CFG, "greedy", settings, evaluate_fn=lambda p: 0.5, log=logs.append)
    assert [h["beta"] for h in hist] == [1.0, 0.0]
    assert all(0.0 <= h["accuracy"] <= 1.0 and h["eval"] == 0.5 for h in hist)
    losses = [float(line.split("loss ")[1].split()[0]) for line in logs if "epoch" in line]
    assert losses[2] < losses[0]


def test_policy_scheduler_never_takes_a_masked_action_and_sampling_is_reproducible():
    pol = student()
    res = [uavsb3.evaluate(PolicyScheduler(pol, deterministic=False, seed=1), CFG, seeds=[5, 6])
           for _ in range(2)]
    for r in res:
        for rec in r.records:
            assert rec.metrics["no_energy_count"] == 0 and rec.metrics["off_grid_count"] == 0
    assert [x.metrics for x in res[0].records] == [x.metrics for x in res[1].records]
    with pytest.raises(ValueError, match="full_state"):
        sched = PolicyScheduler(pol)
        sched.reset(1)
        sched.act(np.zeros((1, 3, 4, 9, 9), np.float32))


def test_sample_actions_respects_masked_logits_and_argmax():
    logits = np.array([[0.0, -1e8, 5.0], [-1e8, -1e8, 0.0]])
    draws = np.stack([sample_actions(logits, False, np.random.default_rng(s)) for s in range(200)])
    assert set(draws[:, 0]) <= {0, 2} and (draws[:, 1] == 2).all()
    assert sample_actions(logits, True, np.random.default_rng(0)).tolist() == [2, 2]


@pytest.mark.parametrize("bad", [dict(chunk=0), dict(burn_in=50), dict(rounds=-1),
                                 dict(beta_decay=1.0), dict(n_uavs=12), dict(n_uavs=[4, 0]),
                                 dict(n_uavs="4"), dict(n_uavs=[4, True])])
def test_bad_settings_are_refused_by_name(bad):
    with pytest.raises(ValueError, match=next(iter(bad))):
        DaggerSettings(**bad)


def test_train_with_warm_start_clones_then_fits_the_critic_with_the_actor_frozen(tmp_path):
    import yaml

    from uavsb3.training.run import train
    from uavsb3.training.warm_start import critic_only, critic_parameters

    cfg = ScenarioConfig.preset("paper-uniform", n_uavs=3, grid=(5, 5), horizon=20)
    hp = {"policy": "DualEnergyCnnLstmPolicy", "learning_starts": 0, "buffer_size": 6,
          "policy_kwargs": {"lstm_hidden_size": 8}, "scenario": {"obs_own_action": True},
          "warm_start": {"rounds": 1, "n_envs": 1, "chunk": 10, "burn_in": 2,
                         "batch_chunks": 2, "epochs_first": 1, "epochs": 1}}
    run = train("a2c_lstm", cfg, 120, seed=1, n_envs=1, hyperparams=hp, run_dir=tmp_path / "r",
                warm_start="greedy", critic_warmup=60, eval_freq=0)
    record = yaml.safe_load((run / "warm_start.yml").read_text())
    assert record["teacher"] == "greedy" and len(record["rounds"]) == 2
    assert record["critic_warmup"]["timesteps"] == 60
    config = yaml.safe_load((run / "config.yml").read_text())
    assert config["scenario"]["obs_own_action"] is True  # the entry's scenario mapping
    assert config["warm_start"]["teacher"] == "greedy"
    assert (run / "model.zip").exists()
    # critic_only: the actor's parameters do not move, the critic's do.
    pol = student()
    critic = {id(p) for p in critic_parameters(pol)}
    assert critic and all("critic" in n or "value_net" in n
                          for n, p in pol.named_parameters() if id(p) in critic)
    with critic_only(pol):
        frozen = [n for n, p in pol.named_parameters() if not p.requires_grad]
        assert "features_extractor.high_cnn.1.weight" in frozen
        assert "action_net.high.weight" in frozen
    assert all(p.requires_grad for p in pol.parameters())


def test_refresh_states_reproduces_the_states_collection_stored():
    from uavsb3.training.warm_start import refresh_states

    pol = student()
    data = collect(pol, "greedy", CFG, seeds=[3, 4], beta=1.0, chunk=5)
    stored = data.states.copy()
    data.states[:] = 0.0
    refresh_states(pol, data, batch=4)  # several batches of trajectories
    assert np.allclose(data.states, stored, atol=1e-3)  # obs are stored as float16
    assert np.abs(stored).sum() > 0


def test_a_mixed_u_round_pools_fields_of_every_size_on_distinct_seeds():
    """DaggerSettings(n_uavs=...): one part per swarm size, n_envs fields each, UAV count of
    that size; one size reproduces the single-size round (same fields and labels)."""
    settings = DaggerSettings(n_envs=2, chunk=10, burn_in=0, n_uavs=[2, 4])
    assert settings.n_uavs == (2, 4)
    pol = student()
    parts = round_parts(pol, "greedy", CFG, settings, k=0, beta=1.0)
    assert [p.n_seq for p in parts] == [2 * 2, 2 * 4]  # fields x UAVs of each size
    assert [len(p) for p in parts] == [2 * 2 * 2, 2 * 2 * 4]  # chunks x fields x UAVs
    # The teacher alone on those fields: size i uses fields 100_000 + 2 i + e (seed 1).
    for i, (part, n) in enumerate(zip(parts, (2, 4), strict=True)):
        ref = uavsb3.evaluate(uavsb3.schedulers.make_scheduler("greedy"),
                              CFG.replace(n_uavs=n), seeds=[100_000 + 2 * i, 100_001 + 2 * i])
        assert part.coverage == pytest.approx([r.metrics["coverage_ratio"] for r in ref.records])
    one = round_parts(pol, "greedy", CFG, DaggerSettings(n_envs=2, chunk=10, burn_in=0), 0, 1.0)
    direct = collect(pol, "greedy", CFG, seeds=[100_000, 100_001], beta=1.0, chunk=10,
                     rng_seed=1_000)
    assert len(one) == 1 and np.array_equal(one[0].labels, direct.labels)


def _mlp_teacher() -> PolicyScheduler:
    th.manual_seed(3)
    return PolicyScheduler(build_student("mlp", student_config(CFG)).policy, deterministic=False,
                           seed=5)


@pytest.mark.parametrize("skip", [False, True], ids=["plain", "lstm_skip"])
def test_memory_off_makes_the_lstm_state_irrelevant_to_every_output(skip):
    cfg = student_config(CFG)
    pol = build_student("dual", cfg, policy_kwargs={"lstm_skip": skip}).policy
    assert memory_off(pol) == 4  # high and low LSTM of the actor and of the critic
    obs = th.rand(6, *pol.observation_space.shape)
    n_layers, _, hidden = pol.lstm_hidden_state_shape
    zeros = th.zeros(n_layers, 6, hidden)
    noise = (th.randn(n_layers, 6, hidden), th.randn(n_layers, 6, hidden))
    with th.no_grad():
        from_zero, _ = pol.get_distribution(obs, (zeros, zeros), th.zeros(6))
        from_noise, _ = pol.get_distribution(obs, noise, th.zeros(6))
    assert th.allclose(from_zero.distribution.logits, from_noise.distribution.logits, atol=1e-6)
    # The LSTM outputs themselves ignore the state; with the memory on they do not.
    x = th.rand(1, 6, pol.lstm_actor.input_size)
    on = build_student("dual", cfg, policy_kwargs={"lstm_skip": skip}).policy
    with th.no_grad():
        assert th.allclose(pol.lstm_actor(x, (zeros, zeros))[0], pol.lstm_actor(x, noise)[0],
                           atol=1e-6)
        assert not th.allclose(on.lstm_actor(x, (zeros, zeros))[0], on.lstm_actor(x, noise)[0],
                               atol=1e-2)


def test_a_policy_teacher_labels_with_its_masked_distribution():
    cfg = student_config(CFG)
    data = collect(build_student("mlp", cfg).policy, _mlp_teacher(), cfg, seeds=[3], beta=1.0,
                   chunk=10)
    assert data.probs is not None and data.probs.shape == (*data.labels.shape, 11)
    probs = data.probs.astype(np.float64)
    assert np.allclose(probs.sum(-1), 1.0, atol=1e-2)
    assert (probs[~data.masks] == 0).all()  # no mass on a masked action
    drawn = np.take_along_axis(probs, data.labels[..., None], -1)[..., 0]
    assert (drawn > 0).all()  # every label is a draw from the teacher's distribution
    with pytest.raises(ValueError, match="rule teacher"):
        TeacherData.concat([data, collect(build_student("mlp", cfg).policy, "greedy", cfg,
                                          seeds=[3], beta=1.0, chunk=10)])


def test_memoryless_distillation_trains_on_samples_and_keeps_the_memory_off():
    cfg = student_config(CFG)
    pol = build_student("dual", cfg).policy
    settings = DaggerSettings(rounds=1, n_envs=2, chunk=10, burn_in=0, epochs_first=3, epochs=3,
                              batch_samples=32, memory=False)
    history = dagger(pol, cfg, _mlp_teacher(), settings, log=lambda s: None)
    assert len(history) == 2
    for lstm in (m for m in pol.modules() if isinstance(m, th.nn.LSTM)):
        assert (lstm.weight_hh_l0 == 0).all()
        assert (lstm.bias_ih_l0[lstm.hidden_size:2 * lstm.hidden_size] == FORGET_OFF_BIAS).all()
    # Trained on the soft targets: the student's distribution moved toward the teacher's.
    data = collect(pol, _mlp_teacher(), cfg, seeds=[7], beta=1.0, chunk=10)
    obs = th.as_tensor(data.obs.reshape(-1, *data.obs.shape[2:]).astype(np.float32))
    target = th.as_tensor(data.probs.reshape(-1, 11).astype(np.float32))
    fresh = build_student("dual", cfg).policy
    memory_off(fresh)

    def kl(p) -> float:
        from uavsb3.policies.masking import mask_logits
        with th.no_grad():
            logp = th.log_softmax(mask_logits(_sample_logits(p, obs),
                                              data.masks.reshape(-1, 11)), -1)
        return float((target * (th.log(target.clamp(min=1e-8)) - logp)).sum(-1).mean())

    assert kl(pol) < 0.5 * kl(fresh)


# ---------------------------------------------------------------------- settings that count
ROOT = Path(__file__).resolve().parents[1]


class _Validated(Exception):
    """train() got past every check to its first file."""


@pytest.fixture
def validate_only(monkeypatch):
    """train() stops at its first write (config.yml), and replays map no memory."""
    from uavsb3.algorithms.recurrent.buffers import TrajectoryReplayBuffer
    from uavsb3.training import run as run_module

    def stop(*args, **kwargs):
        raise _Validated

    original = TrajectoryReplayBuffer.__init__

    def lazy(self, *args, **kwargs):
        original(self, *args, **{**kwargs, "prefault": False})

    monkeypatch.setattr(run_module, "atomic_write_yaml", stop)
    monkeypatch.setattr(TrajectoryReplayBuffer, "__init__", lazy)


def _card_argv(command: str) -> list[str]:
    """A card's command as argv: its values with spaces (``[16, 32]``) joined again."""
    out: list[str] = []
    for token in shlex.split(command):
        if out and out[-1].count("[") > out[-1].count("]"):
            out[-1] += " " + token
        else:
            out.append(token)
    return out


def _train_cards() -> list:
    cards = []
    for path in sorted((ROOT / "policies").glob("*.json")):
        command = json.loads(path.read_text()).get("command")
        if isinstance(command, str) and command.startswith("scripts/train.py"):
            cards.append(pytest.param(path.name, command, id=path.stem))
    return cards


@pytest.mark.parametrize(("card", "command"), _train_cards())
def test_a_shipped_cards_training_command_passes_the_setting_checks(card, command, tmp_path,
                                                                    validate_only):
    from uavsb3.cli import train as train_cli

    argv = _card_argv(command)[1:] + ["--run-dir", str(tmp_path / "run")]
    with pytest.raises(_Validated):
        if train_cli.main(argv) == 2:
            raise ValueError(f"{card}: its command is refused")


def _entries() -> list:
    out = []
    for path in sorted((ROOT / "uavsb3" / "hyperparams").glob("*.yml")):
        algo = path.stem.removesuffix("_recipe")
        for entry, values in yaml.safe_load(path.read_text()).items():
            out.append(pytest.param(algo, path, entry, bool(values.get("warm_start")),
                                    id=f"{path.stem}-{entry}"))
    return out


@pytest.mark.parametrize(("algo", "path", "entry", "warm"), _entries())
def test_every_shipped_hyperparameter_entry_passes_the_setting_checks(algo, path, entry, warm,
                                                                      tmp_path, validate_only):
    """Each entry as it is meant to run: with a warm start where it holds a warm_start
    mapping (which is refused without one), else from scratch."""
    config = ScenarioConfig.preset("paper-uniform")
    with pytest.raises(_Validated):
        train(algo, config, None, 0, hyperparams=path, hyperparams_entry=entry,
              run_dir=tmp_path / "run", warm_start="epg" if warm else None)
    if warm:
        with pytest.raises(ValueError, match="warm_start mapping is read only with a warm"):
            train(algo, config, None, 0, hyperparams=path, hyperparams_entry=entry,
                  run_dir=tmp_path / "run")


def test_dagger_settings_refuse_what_a_student_would_not_read():
    """Checked against what dagger() and train_bc() read (not a list of guesses): each key
    in the table is idle for that student, and the same key counts where the row says."""
    assert dagger_settings({"rounds": 2, "beta_decay": 0.3}).beta_decay == 0.3
    for given, recurrent, idle in (
            ({"rounds": 0, "epochs": 2}, True, {"epochs"}),
            ({"rounds": 0, "beta_decay": 0.3}, True, {"beta_decay"}),
            ({"rounds": 1, "beta_decay": 0.3}, True, {"beta_decay"}),
            ({"batch_samples": 64}, True, {"batch_samples"}),
            ({"memory": False, "batch_chunks": 8, "burn_in": 2, "refresh_states": True}, True,
             {"batch_chunks", "burn_in", "refresh_states"}),
            ({"memory": False, "batch_samples": 64}, True, set()),
            ({"memory": True, "batch_chunks": 4}, False, {"memory", "batch_chunks"}),
            ({"batch_samples": 64, "epoch_samples": 100}, False, set())):
        settings = DaggerSettings(**given)
        assert set(idle_dagger_settings(given, settings, recurrent)) == idle, given
        if idle:
            with pytest.raises(ValueError, match=f"warm_start.{sorted(idle)[0]}"):
                dagger_settings(given, recurrent=recurrent)
        else:
            assert dagger_settings(given, recurrent=recurrent) == settings
    with pytest.raises(ValueError, match="warm_start: expected a mapping"):
        dagger_settings([("rounds", 1)])
