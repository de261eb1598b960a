"""Policy cards and load_policy: no pickle is ever run, shipped policies
round-trip and act exactly like the SB3-loaded model, and misfits are refused by name."""

from __future__ import annotations

import base64
import json
import pickle
import zipfile
from pathlib import Path

import numpy as np
import pytest
import torch as th

import uavsb3
from uavsb3 import A2CLSTM, ScenarioConfig
from uavsb3.core import UAVSim
from uavsb3.core.io import atomic_save_model
from uavsb3.envs.vec_env import make_vec_env
from uavsb3.schedulers.card import (
    CardError,
    card_for,
    card_preset_config,
    load_policy,
    read_card,
    read_weights,
    weights_sha256,
    with_card_window,
    write_card,
)

DUAL_SMALL = dict(lstm_hidden_size=8, branch_features_dim=8, conv_channels=(4, 4))
CONFIG = ScenarioConfig.preset("paper-uniform", n_uavs=3, horizon=30)


class Marker:
    """Unpickling this writes ``path`` (what a malicious policy file would do)."""

    def __init__(self, path: Path):
        self.path = path

    def __reduce__(self):
        return (Path.write_text, (self.path, "pwned"))


def ship(model, folder: Path, name: str, **kw) -> Path:
    zip_path = atomic_save_model(model, folder / f"{name}.zip")
    write_card(zip_path, card_for(model, CONFIG, preset="paper-uniform",
                                  command="pytest tests/test_policy_card.py", **kw))
    return zip_path


@pytest.fixture(scope="module")
def shipped(tmp_path_factory):
    from sb3_contrib import RecurrentPPO

    from uavsb3.policies import DualEnergyCnnLstmPolicy

    folder = tmp_path_factory.mktemp("policies")
    a2c = A2CLSTM("DualEnergyCnnLstmPolicy", make_vec_env(CONFIG, n_envs=2, seed=0),
                  learning_starts=0, buffer_size=12, train_freq=5, gradient_steps=1, burn_in=3,
                  segment_length=10, seed=0, policy_kwargs=DUAL_SMALL)
    a2c.learn(40 * 6)
    ppo = RecurrentPPO(DualEnergyCnnLstmPolicy, make_vec_env(CONFIG, n_envs=1, seed=0),
                       n_steps=8, batch_size=24, n_epochs=1, seed=0,
                       policy_kwargs={**DUAL_SMALL, "activation_fn": th.nn.Tanh})
    ppo.learn(48)
    from uavsb3 import DRQN

    drqn = DRQN("DualEnergyCnnLstmPolicy", make_vec_env(CONFIG, n_envs=1, seed=0),
                learning_starts=30, buffer_size=300, gradient_steps=1, seed=0,
                policy_kwargs=DUAL_SMALL)
    drqn.learn(90)
    return {"a2c_lstm": (a2c, ship(a2c, folder, "a2c")),
            "recurrent_ppo": (ppo, ship(ppo, folder, "ppo", deterministic=False)),
            "drqn": (drqn, ship(drqn, folder, "drqn"))}


def _masked_predict(model):
    """The SB3-loaded model acting through the first ``predict`` that takes masks: the
    algorithm's own, else its policy's."""
    import inspect

    if "action_masks" in inspect.signature(model.predict).parameters:
        return model

    class Acting:
        predict = staticmethod(model.policy.predict)
    return Acting()


def play(scheduler_or_model, seeds=(3, 4), slots: int = 25, masks: bool = True,
         deterministic: bool = True) -> list[np.ndarray]:
    """Actions of every slot; an SB3-loaded model acts through its own predict (see
    :func:`_masked_predict`), with the env's masks."""
    sim = UAVSim(CONFIG, len(seeds))
    sim.reset(seeds=list(seeds))
    out = []
    if hasattr(scheduler_or_model, "act"):
        scheduler_or_model.reset(len(seeds), list(seeds), CONFIG)
        for _ in range(slots):
            a = scheduler_or_model.act(sim.observe(), sim)
            out.append(a)
            sim.step(a)
        return out
    model, state = scheduler_or_model, None
    n = len(seeds) * CONFIG.n_uavs
    start = np.ones(n, dtype=bool)
    for _ in range(slots):
        obs = sim.observe().reshape(n, *sim.observe().shape[2:])
        kw = {"action_masks": sim.action_masks().reshape(n, -1)} if masks else {}
        a, state = model.predict(obs, state=state, episode_start=start,
                                 deterministic=deterministic, **kw)
        start = np.zeros(n, dtype=bool)
        a = np.asarray(a).reshape(len(seeds), CONFIG.n_uavs)
        out.append(a)
        sim.step(a)
    return out


@pytest.mark.parametrize("algo", ["a2c_lstm", "recurrent_ppo", "drqn"])
def test_round_trip_acts_like_the_sb3_loaded_model(shipped, algo):
    from sb3_contrib import RecurrentPPO

    from uavsb3 import DRQN

    model, zip_path = shipped[algo]
    card = read_card(zip_path)
    assert card["algo"] == algo and card["uav_steps"] == model.num_timesteps
    assert json.loads(zip_path.with_suffix(".json").read_text()) == card  # plain JSON
    cls = {"a2c_lstm": A2CLSTM, "recurrent_ppo": RecurrentPPO, "drqn": DRQN}[algo]
    loaded = cls.load(zip_path)
    sb3_loaded = _masked_predict(loaded)
    ours_sd = load_policy(zip_path).policy.state_dict()
    assert ours_sd.keys() == loaded.policy.state_dict().keys()
    for name, p in loaded.policy.state_dict().items():
        assert th.equal(p, ours_sd[name])
    scheduler = load_policy(zip_path, CONFIG, deterministic=True)
    assert scheduler.masked
    ours, theirs = play(scheduler), play(sb3_loaded)
    assert all(np.array_equal(a, b) for a, b in zip(ours, theirs))
    # Sampled actions: the scheduler's own generator, seeded from the evaluation seeds, so
    # the same seeds give the same draws whatever torch's global generator holds.
    if algo != "drqn":
        sampled = load_policy(zip_path, deterministic=False)
        th.manual_seed(7)
        ours = play(sampled)
        th.manual_seed(8)
        again = play(load_policy(zip_path, deterministic=False))
        assert all(np.array_equal(a, b) for a, b in zip(ours, again))


def test_masked_actions_never_chosen(shipped):
    scheduler = load_policy(shipped["recurrent_ppo"][1], deterministic=False)
    sim = UAVSim(CONFIG.replace(initial_battery=0.0), 2)
    sim.reset(seeds=[0, 1])
    scheduler.reset(2, [0, 1], sim.config)
    for _ in range(10):
        masks = sim.action_masks()
        a = scheduler.act(sim.observe(), sim)
        assert np.take_along_axis(masks, a[..., None], axis=2).all()
        sim.step(a)


def test_exported_and_evaluates(shipped):
    from uavsb3.evaluation import evaluate

    assert uavsb3.load_policy is load_policy
    result = evaluate(load_policy(shipped["a2c_lstm"][1]), CONFIG, [0, 1])
    assert result.values("coverage_ratio").shape == (2,)


def _rewrite(src: Path, dst: Path, **members: bytes) -> Path:
    with zipfile.ZipFile(src) as zin, zipfile.ZipFile(dst, "w") as zout:
        for item in zin.infolist():
            zout.writestr(item, members.get(item.filename, zin.read(item.filename)))
    dst.with_suffix(".json").write_text(src.with_suffix(".json").read_text())
    return dst


def test_malicious_data_pickle_is_never_run(shipped, tmp_path):
    marker = tmp_path / "marker_data"
    payload = pickle.dumps(Marker(marker))
    src = shipped["a2c_lstm"][1]
    with zipfile.ZipFile(src) as zf:
        data = json.loads(zf.read("data"))
    for key in ("policy_class", "observation_space", "action_space", "lr_schedule"):
        data[key] = {":type:": "evil", ":serialized:": base64.b64encode(payload).decode()}
    evil = _rewrite(src, tmp_path / "evil_data.zip", data=json.dumps(data).encode())
    scheduler = load_policy(evil)  # `data` is never read: it loads and acts
    assert scheduler.act(np.zeros((1, 3, 4, 9, 9), np.float32), _sim()).shape == (1, 3)
    assert not marker.exists()
    pickle.loads(payload)  # the control: the payload is live
    assert marker.read_text() == "pwned"


@pytest.mark.parametrize("form", ["torch.save", "raw pickle"])
def test_malicious_weights_pickle_is_refused(shipped, tmp_path, form):
    marker = tmp_path / "marker_pth"
    if form == "torch.save":
        buf = tmp_path / "evil.pth"
        th.save({"w": Marker(marker)}, buf)
        payload = buf.read_bytes()
    else:
        payload = pickle.dumps({"w": Marker(marker)})
    evil = _rewrite(shipped["a2c_lstm"][1], tmp_path / "evil_pth.zip",
                    **{"policy.pth": payload})
    with pytest.raises(CardError, match=r"policy\.pth refused.*weights_only=True"):
        load_policy(evil)
    with pytest.raises(CardError, match="refused"):
        read_weights(evil)
    assert not marker.exists()
    if form == "torch.save":  # the control: an unrestricted torch.load runs it
        th.load(tmp_path / "evil.pth", weights_only=False)
        assert marker.exists()


def _sim(config: ScenarioConfig = CONFIG) -> UAVSim:
    sim = UAVSim(config, 1)
    sim.reset(seeds=[0])
    return sim


def test_mismatch_refused_with_the_difference(shipped, tmp_path):
    zip_path = shipped["a2c_lstm"][1]
    wide = CONFIG.replace(obs_radius_m=137.5)
    with pytest.raises(CardError, match=r"observation space.*\(4, 9, 9\).*\(4, 11, 11\)"):
        load_policy(zip_path, wide)
    scheduler = load_policy(zip_path)
    with pytest.raises(CardError, match="observation space"):
        scheduler.reset(1, [0], wide)
    with pytest.raises(CardError, match=r"observation shape is \(4, 9, 9\)"):
        scheduler.act(np.zeros((1, 3, 4, 11, 11), np.float32), None)
    card = read_card(zip_path)
    other = tmp_path / "chan.zip"
    other.write_bytes(zip_path.read_bytes())
    write_card(other, {**card, "obs_channels": ["remaining_demand", "free_slots", "mask",
                                                "battery", "position"]})
    with pytest.raises(CardError, match=r"channel layout.*position"):
        load_policy(other)
    write_card(other, {**card, "action_space": {"n": 12}})
    with pytest.raises(CardError, match=r"action space.*Discrete\(12\).*Discrete\(11\)"):
        load_policy(other, CONFIG)
    # A different swarm size or charging rate is not a misfit: policies share parameters.
    load_policy(zip_path, CONFIG.replace(n_uavs=7, charge_kj=2.0))


def test_card_refuses_classes_outside_the_allow_list(shipped, tmp_path):
    card = read_card(shipped["a2c_lstm"][1])
    with pytest.raises(CardError, match="policy_class 'os.system' is not one of"):
        write_card(tmp_path / "x.json", {**card, "policy_class": "os.system"})
    bad = {**card, "policy_kwargs": {"activation_fn": {"__class__": "subprocess.Popen"}}}
    with pytest.raises(CardError, match="subprocess.Popen.*not one a card may name"):
        write_card(tmp_path / "x.json", bad)
    (tmp_path / "x.json").write_text(json.dumps(bad))
    with pytest.raises(CardError, match="subprocess.Popen"):
        read_card(tmp_path / "x.json")
    with pytest.raises(CardError, match="a function cannot be stored"):
        write_card(tmp_path / "y.json", {**card, "policy_kwargs": {"f": lambda: 0}})
    assert not (tmp_path / "y.json").exists()


def test_a_card_names_its_weights_by_content_and_another_zip_is_refused(shipped, tmp_path):
    a2c, a2c_zip = shipped["a2c_lstm"]
    ppo_zip = shipped["recurrent_ppo"][1]
    card = read_card(a2c_zip)
    digest = weights_sha256(read_weights(a2c_zip))
    assert card["weights_sha256"] == digest  # write_card stamped it from the zip beside
    # the same weights saved again: the same digest
    again = atomic_save_model(a2c, tmp_path / "again.zip")
    assert weights_sha256(read_weights(again)) == digest
    # ... and in a zip of other bytes (its members re-dated: a save within the same two
    # seconds of the zip's clock writes the same bytes, so the save alone cannot show it)
    redated = tmp_path / "redated.zip"
    with zipfile.ZipFile(a2c_zip) as src, zipfile.ZipFile(redated, "w") as dst:
        for info in src.infolist():
            dst.writestr(zipfile.ZipInfo(info.filename, (2000, 1, 1, 0, 0, 0)), src.read(info))
    assert redated.read_bytes() != a2c_zip.read_bytes()
    assert weights_sha256(read_weights(redated)) == digest
    loaded = load_policy(a2c_zip)
    assert loaded.weights_sha256 == digest and loaded.version == f"a2c@{digest[:12]}"
    # the card of one build beside the zip of another (same architecture, other weights)
    swapped = tmp_path / "swapped.zip"
    swapped.write_bytes(ppo_zip.read_bytes())
    ppo_card = read_card(ppo_zip)
    swapped.with_suffix(".json").write_text(json.dumps({**ppo_card, "weights_sha256": digest}))
    with pytest.raises(CardError, match="different builds"):
        load_policy(swapped)


def test_weights_that_do_not_match_the_card(shipped, tmp_path):
    card = read_card(shipped["a2c_lstm"][1])
    other = tmp_path / "big.zip"
    other.write_bytes(shipped["a2c_lstm"][1].read_bytes())
    write_card(other, {**card, "policy_kwargs": {**card["policy_kwargs"],
                                                 "lstm_hidden_size": 16}})
    with pytest.raises(CardError, match="has shape .* expects"):
        load_policy(other)


def test_evaluate_cli_loads_through_the_card(shipped, tmp_path, capsys):
    import importlib.util

    spec = importlib.util.spec_from_file_location(
        "evaluate_cli", Path(__file__).resolve().parents[1] / "scripts" / "evaluate.py")
    cli = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(cli)
    zip_path = shipped["a2c_lstm"][1]
    common = ["--n-uavs", "3", "--seeds", "0", "--horizon", "5", "--no-bound"]
    assert cli.main(["--scheduler", "model", "--model", str(zip_path), *common]) == 0
    assert "CardPolicyScheduler(a2c" in capsys.readouterr().out
    bare = tmp_path / "bare.zip"
    bare.write_bytes(zip_path.read_bytes())
    with pytest.raises(SystemExit):
        cli.main(["--scheduler", "model", "--model", str(bare), *common])
    assert "--trust-pickle" in capsys.readouterr().err
    assert cli.main(["--scheduler", "model", "--model", str(bare), "--trust-pickle",
                     "--algo", "a2c_lstm", *common]) == 0


def test_with_card_window_takes_the_cards_radius_and_nothing_else():
    wide = {"scenario": {"preset": "paper-uniform", "config": {"obs_radius_m": 237.5,
                                                               "n_uavs": 99}}}
    assert with_card_window(wide, CONFIG) == CONFIG.replace(obs_radius_m=237.5)
    assert with_card_window({"scenario": {"config": None}}, CONFIG) is CONFIG
    assert with_card_window({"scenario": {"config": {"obs_radius_m": CONFIG.obs_radius_m}}},
                            CONFIG) is CONFIG


def test_card_preset_config_rebuilds_the_preset_and_names_a_missing_field():
    card = {"scenario": {"preset": "paper-clustered", "n_uavs": 8, "charge_kj": 0.5}}
    assert card_preset_config(card) == ScenarioConfig.preset("paper-clustered", n_uavs=8,
                                                            charge_kj=0.5)
    with pytest.raises(CardError, match="scenario.charge_kj"):
        card_preset_config({"scenario": {"preset": "paper-uniform", "n_uavs": 8}})
