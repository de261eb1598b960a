"""Local intent sharing (ScenarioConfig.obs_intents, docs/model.md §14.1, docs/obs.md §7) on
hand-built fields: who sees whose choice, in which turn order, and the policies that act in it.

The turn order of a slot is drawn from the episode's key alone (docs/model.md §4), so a field's
UAV cells can be laid out after reading it: the tests below place "first", "second" and
"third" by their turn positions."""

from __future__ import annotations

import numpy as np
import pytest
import torch as th
from gymnasium import spaces
from helpers import hand_sim
from sb3_contrib.common.recurrent.policies import RecurrentActorCriticPolicy
from stable_baselines3.common.policies import ActorCriticPolicy

from uavsb3 import ScenarioConfig, evaluate, make_vec_env, parallel_env
from uavsb3.algorithms.drqn.policies import DualEnergyQPolicy
from uavsb3.core.sim import (
    CHARGE,
    INTENT_CHANNEL_NAMES,
    N_ACTIONS,
    REST,
    SERVE,
    UAVSim,
    obs_channel_names,
)
from uavsb3.schedulers import EPGScheduler, make_scheduler
from uavsb3.schedulers.card import load_policy
from uavsb3.schedulers.policy import PolicyScheduler
from uavsb3.training.expert_iteration import ExpertIterationSettings, make_expert
from uavsb3.training.imitation import build_student, imitate, student_config
from uavsb3.training.ship import ship_run
from uavsb3.training.warm_start import DaggerSettings, collect

CENTRE = 4  # the window centre of W = 9 (observation disk of radius 4.5 cells)
FLY_E = 5   # fly east: column + 1
DEMAND = {(3, 3): 1}


def _order(**kw) -> np.ndarray:
    """The first slot's turn order of a three-UAV hand field (seed 0): it depends on the seed
    only, not on where the UAVs are."""
    return hand_sim([(0, 0)] * 3, DEMAND, **kw).turn_order()[0]


def _placed(cells: dict[str, tuple[int, int]], stations=((0, 0, 2),), **kw) -> UAVSim:
    """A hand field with the UAVs at turn positions first, second, third at ``cells``."""
    order = _order(stations=stations, **kw)
    positions = [None] * 3
    for k, name in enumerate(("first", "second", "third")):
        positions[order[k]] = cells[name]
    sim = hand_sim(positions, DEMAND, stations=stations, obs_intents=True, **kw)
    assert np.array_equal(sim.turn_order()[0], order)
    return sim


def _intents(sim: UAVSim, obs: np.ndarray, uav: int) -> dict[str, np.ndarray]:
    names = obs_channel_names(sim.config)
    return {name: obs[0, uav, names.index(name)] for name in INTENT_CHANNEL_NAMES}


def _chosen(sim: UAVSim, by_position: tuple[int, int, int]) -> np.ndarray:
    chosen = np.empty((1, 3), dtype=np.int64)
    chosen[0, sim.turn_order()[0]] = by_position
    return chosen


def test_channels_come_before_last_action_and_only_with_the_option():
    cfg = ScenarioConfig(obs_intents=True, obs_neighbours=True, obs_last_action=True)
    assert obs_channel_names(cfg)[4:] == ("neighbours", "neighbour_battery", *INTENT_CHANNEL_NAMES,
                                          "last_action")
    assert not set(INTENT_CHANNEL_NAMES) & set(obs_channel_names(ScenarioConfig()))
    assert ScenarioConfig().obs_intents is False
    sim = UAVSim(ScenarioConfig.preset("paper-uniform", n_uavs=4, obs_intents=True), 2)
    sim.reset(seeds=[0, 1])
    assert sim.observe().shape == (2, 4, 7, 9, 9)


@pytest.mark.parametrize("bad", ["yes", 1, None])
def test_bad_values_are_refused_by_name(bad):
    with pytest.raises(ValueError, match="obs_intents"):
        ScenarioConfig(obs_intents=bad)


def test_second_sees_exactly_the_first_ones_serve():
    # second two columns east of first; third at (6, 6), offset (3, 5) from first: outside
    # first's disk (5.83 cells) and inside second's (offset (3, 3), 4.24 cells).
    sim = _placed({"first": (3, 1), "second": (3, 3), "third": (6, 6)})
    first, second, third = sim.turn_order()[0]
    obs = sim.observe_with_intents(_chosen(sim, (SERVE, SERVE, SERVE)))
    seen = _intents(sim, obs, second)
    # first's service disk (radius 2.5 cells) around window (4, 2), on the grid and in the disk
    # of second: grid (r, c) is window (r - 3 + 4, c - 3 + 4).
    expected = np.zeros((9, 9))
    for r in range(7):
        for c in range(7):
            if np.hypot(r - 3, c - 1) <= 2.5 and np.hypot(r - 3, c - 3) <= 4.5:
                expected[r + 1, c + 1] = 1.0  # min(1, D) / D with D = 1
    assert np.array_equal(seen["intent_serve"], expected)
    assert not seen["intent_charge"].any() and not seen["intent_fly"].any()
    # first sees nothing (no one before it); third sees second's serve but not first's
    # (first is outside third's disk).
    assert not any(m.any() for m in _intents(sim, obs, first).values())
    third_serve = _intents(sim, obs, third)["intent_serve"]
    assert third_serve[CENTRE - 3, CENTRE - 3] == 1.0  # second's own cell, offset (-3, -3)
    assert third_serve[CENTRE - 3, CENTRE - 5] == 0.0  # first's cell: not covered by second


def test_charge_and_fly_intents_and_nothing_from_later_uavs():
    sim = _placed({"first": (0, 0), "second": (2, 2), "third": (2, 3)})
    first, second, third = sim.turn_order()[0]
    obs = sim.observe_with_intents(_chosen(sim, (CHARGE, FLY_E, REST)))
    # second: first's CHARGE at its station cell (0, 0), offset (-2, -2).
    charge = _intents(sim, obs, second)["intent_charge"]
    assert charge[CENTRE - 2, CENTRE - 2] == 0.5 and np.count_nonzero(charge) == 1  # L = 2
    assert not _intents(sim, obs, second)["intent_fly"].any()  # its own FLY is not shown
    # third: the CHARGE at offset (-2, -3) and second's FLY target (2, 3) = third's own cell.
    seen = _intents(sim, obs, third)
    assert seen["intent_charge"][CENTRE - 2, CENTRE - 3] == 0.5
    assert seen["intent_fly"][CENTRE, CENTRE] == 0.5 and np.count_nonzero(seen["intent_fly"]) == 1
    # first, earliest, sees neither of the later choices.
    assert not any(m.any() for m in _intents(sim, obs, first).values())


def test_upto_counts_only_the_uavs_that_have_chosen():
    sim = _placed({"first": (3, 1), "second": (3, 3), "third": (3, 4)})
    first, second, third = sim.turn_order()[0]
    chosen = np.full((1, 3), -1)  # not chosen yet: never read
    chosen[0, first] = SERVE
    one = sim.observe_with_intents(chosen, upto=1)
    full = sim.observe_with_intents(_chosen(sim, (SERVE, CHARGE, REST)))
    # The row of the UAV at position k is final once upto >= k.
    assert np.array_equal(one[0, first], full[0, first])
    assert np.array_equal(one[0, second], full[0, second])
    assert _intents(sim, one, third)["intent_serve"].any()  # first's serve, nothing else yet
    assert not _intents(sim, one, third)["intent_charge"].any()
    assert _intents(sim, full, third)["intent_charge"][CENTRE, CENTRE - 1] == 0.5
    # upto = 0: no one has chosen: the plain observation, whose intent channels are 0.
    assert np.array_equal(sim.observe_with_intents(chosen, upto=0), sim.observe())
    assert not sim.observe()[0, :, 4:].any()
    # rows: one UAV each, equal to its row of the whole.
    rows = sim.observe_with_intents(chosen, upto=1, rows=([0, 0], [third, second]))
    assert np.array_equal(rows, one[0, [third, second]])


def test_the_other_channels_are_the_paper_observation():
    cfg = ScenarioConfig.preset("paper-clustered", n_uavs=6, horizon=5)
    on, off = UAVSim(cfg.replace(obs_intents=True), 2), UAVSim(cfg, 2)
    for s in (on, off):
        s.reset(seeds=[3, 4])
    rng = np.random.default_rng(0)
    for _ in range(5):
        chosen = rng.integers(0, N_ACTIONS, size=(2, 6))
        seen = on.observe_with_intents(chosen)
        assert np.array_equal(seen[:, :, :4], off.observe())
        assert seen.min() >= 0.0 and seen.max() <= 1.0
        assert np.array_equal(off.observe(as_config=on.config), on.observe())
        assert np.array_equal(off.observe_with_intents(chosen, as_config=on.config), seen)
        on.step(chosen)
        off.step(chosen)


def test_the_intent_order_is_the_one_charging_and_credit_use():
    # Two UAVs on one station cell with one slot and a d = 1 demand: each slot, the one whose
    # observation shows no intent (first in turn) charges / is paid, the other sees the
    # first's choice on its own cell and loses.
    for action, channel in ((CHARGE, "intent_charge"), (SERVE, "intent_serve")):
        sim = hand_sim([(3, 3), (3, 3)], DEMAND, stations=((3, 3, 1),), battery=0.5,
                       horizon=8, obs_intents=True)
        for _ in range(8):
            chosen = np.full((1, 2), action)
            obs = sim.observe_with_intents(chosen)
            names = obs_channel_names(sim.config)
            sees = obs[0, :, names.index(channel), CENTRE, CENTRE] > 0
            assert sees.sum() == 1
            first = int(np.flatnonzero(~sees)[0])
            assert sim.turn_order()[0, 0] == first
            result = sim.step(chosen)
            if action == CHARGE:
                assert result.charged[0].tolist() == [u == first for u in range(2)]
            else:
                assert result.rewards[0, first] == 1.0 and result.rewards[0, 1 - first] == 0.0


def test_failed_uavs_show_a_rest():
    sim = hand_sim([(3, 3), (3, 3)], DEMAND, obs_intents=True,
                   failures={"slots": [0, 0], "uavs": [0, 1]})
    assert not sim.observe_with_intents(np.full((1, 2), SERVE))[0, :, 4:].any()


def test_bad_calls_name_their_argument():
    sim = hand_sim([(3, 3), (3, 4)], DEMAND, obs_intents=True)
    with pytest.raises(ValueError, match="chosen: expected an integer array of shape"):
        sim.observe_with_intents(np.zeros((1, 3), dtype=int))
    with pytest.raises(ValueError, match=r"chosen: expected ids in \[0, 10\]"):
        sim.observe_with_intents(np.full((1, 2), 11))
    with pytest.raises(ValueError, match=r"upto: expected a turn position in \[0, 2\]"):
        sim.observe_with_intents(np.zeros((1, 2), dtype=int), upto=3)
    plain = hand_sim([(3, 3), (3, 4)], DEMAND)
    with pytest.raises(ValueError, match="obs_intents: observe_with_intents needs"):
        plain.observe_with_intents(np.zeros((1, 2), dtype=int))
    cfg = ScenarioConfig.preset("paper-uniform", n_uavs=3, horizon=4, obs_intents=True)
    with pytest.raises(ValueError, match="obs_intents: the PettingZoo parallel env"):
        parallel_env(cfg)
    for backend in ("native", "supersuit"):
        with pytest.raises(ValueError, match="obs_intents"):
            make_vec_env(cfg, backend=backend)
    with pytest.raises(ValueError, match="obs_intents: .* acts for every UAV at once"):
        evaluate(make_scheduler("serve"), cfg, seeds=[0])


# ---------------------------------------------------------------------- acting in turn order
CFG = ScenarioConfig.preset("paper-clustered", n_uavs=5, horizon=6, battery_kj=4.0,
                            obs_intents=True)


def _policy(kind: str):
    th.manual_seed(0)
    obs_space = spaces.Box(0.0, 1.0, (len(obs_channel_names(CFG)), 9, 9), np.float32)
    act_space = spaces.Discrete(N_ACTIONS)
    if kind == "recurrent":
        return RecurrentActorCriticPolicy(obs_space, act_space, lambda _: 0.0,
                                          lstm_hidden_size=8, net_arch=[16])
    if kind == "q":
        # branch_inputs="all": the paper's branches read channels 0-3 only, no intent.
        return DualEnergyQPolicy(obs_space, act_space, lambda _: 0.0, branch_features_dim=8,
                                 conv_channels=(4, 4), lstm_hidden_size=8,
                                 features_extractor_kwargs={"branch_inputs": "all"})
    return ActorCriticPolicy(obs_space, act_space, lambda _: 0.0, net_arch=[16])


@pytest.mark.parametrize("kind", ["feedforward", "recurrent", "q"])
def test_a_policy_acts_in_turn_order(kind):
    """Each slot's turn-by-turn choices equal one batched forward, from the slot's starting
    state, on the observations with every earlier choice (a row is final once its turn has
    come), and each UAV's recurrent state advances once a slot."""
    sim = UAVSim(CFG, 3)
    sim.reset(seeds=[0, 1, 2])
    turns = PolicyScheduler(_policy(kind), deterministic=True)
    whole = PolicyScheduler(_policy(kind), deterministic=True)
    turns.reset(3, [0, 1, 2], CFG)
    whole.reset(3, [0, 1, 2], CFG)
    for _ in range(CFG.horizon):
        actions = turns.act(sim.observe(), sim)
        seen = sim.observe_with_intents(actions)
        masks = sim.action_masks().reshape(-1, N_ACTIONS)
        logits = whole.logits(seen, masks).numpy()
        assert np.allclose(turns.last_logits, logits, atol=1e-5)
        assert np.array_equal(actions.ravel(), turns.last_logits.argmax(axis=1))
        if kind != "feedforward":
            for a, b in zip(turns._state, whole._state, strict=True):
                assert np.allclose(np.asarray(a), np.asarray(b), atol=1e-5)
        sim.step(actions)


def test_evaluate_on_intents_is_seeded_and_reproducible():
    results = []
    for _ in range(2):
        policy = PolicyScheduler(_policy("recurrent"), deterministic=False, seed=3)
        results.append(evaluate(policy, CFG, seeds=[5, 6], record_ssl=True))
    a, b = results
    assert a.config.obs_intents
    assert [r.metrics for r in a.records] == [r.metrics for r in b.records]
    assert all(np.array_equal(x.ssl, y.ssl) for x, y in zip(a.records, b.records, strict=True))
    # The same seeds give the same fields as any other method's.
    serve = evaluate(make_scheduler("serve"), CFG.replace(obs_intents=False), seeds=[5, 6])
    for x, y in zip(a.records, serve.records, strict=True):
        assert all(np.array_equal(x.initial_state[k], y.initial_state[k])
                   for k in x.initial_state)


# ---------------------------------------------------------------------- the AEC face
@pytest.mark.parametrize("intents", [False, True])
def test_aec_env_passes_the_pettingzoo_api_and_seed_tests(intents):
    from pettingzoo.test import api_test, seed_test

    from uavsb3.envs.aec import aec_env

    cfg = ScenarioConfig.preset("paper-uniform", n_uavs=3, horizon=6, obs_intents=intents)
    api_test(aec_env(cfg), num_cycles=40)
    seed_test(lambda: aec_env(cfg), num_cycles=40)


def test_aec_env_takes_turns_in_the_slot_order_and_plays_the_parallel_slot():
    from uavsb3.envs.aec import aec_env

    cfg = ScenarioConfig.preset("paper-clustered", n_uavs=4, horizon=5, battery_kj=3.0)
    aec = aec_env(cfg.replace(obs_intents=True))
    par = parallel_env(cfg)
    aec.reset(seed=7)
    par_obs, _ = par.reset(seed=7)
    rng = np.random.default_rng(0)
    for _ in range(cfg.horizon):
        order = aec.sim.turn_order()[0]
        chosen = np.full((1, 4), -1)
        for k, u in enumerate(order):
            agent = f"uav_{u}"
            assert aec.agent_selection == agent
            obs, _, _, truncated, info = aec.last()
            assert not truncated
            assert np.array_equal(obs[:4], par_obs[agent][:4])  # the paper's channels
            assert np.array_equal(obs, aec.sim.observe_with_intents(chosen, upto=k)[0, u])
            action = int(rng.choice(np.flatnonzero(info["action_mask"])))
            chosen[0, u] = action
            aec.step(action)
        par_obs, rewards, _, truncations, _ = par.step(
            {f"uav_{u}": int(a) for u, a in enumerate(chosen[0])})
        assert aec._cumulative_rewards == rewards  # the slot's reward, for every agent
    assert all(truncations.values()) and all(aec.truncations.values())
    assert aec.infos["uav_0"]["coverage_ratio"] == par.sim.episode_metrics(0)["coverage_ratio"]
    for _ in aec.agent_iter():  # each agent's dead step, then the episode is over
        assert aec.last()[3]
        aec.step(None)
    assert aec.agents == []


# ---------------------------------------------------------------------- learning with intents
def test_dagger_data_shows_what_the_earlier_uavs_executed():
    """collect on local intent sharing: each UAV's recorded observation is the one it acted
    on in the slot's turn order, its intents being what the UAVs before it executed (the
    teacher's action where the teacher executes): with beta = 1 the teacher's profile."""
    config = student_config(CFG)
    policy = build_student("mlp", config, seed=0).policy
    for beta in (1.0, 0.0):
        seeds = [7, 8]
        data = collect(policy, "epg", config, seeds, beta=beta, chunk=CFG.horizon)
        # Replay: the same fields, EPG, and the executed actions read from the data's prev.
        sim = UAVSim(config, len(seeds))
        sim.reset(seeds=seeds)
        epg = make_scheduler("epg")
        epg.reset(len(seeds), seeds=seeds, config=config)
        E, U = len(seeds), config.n_uavs
        prev = data.prev.reshape(E * U, -1).T  # (T, N): the action executed the slot before
        obs = data.obs.reshape(E * U, CFG.horizon, *data.obs.shape[2:]).swapaxes(0, 1)
        labels = data.labels.reshape(E * U, -1).T
        for t in range(CFG.horizon - 1):
            teacher = epg.act(None, sim)
            assert np.array_equal(labels[t], teacher.ravel())
            executed = prev[t + 1].reshape(E, U)
            if beta == 1.0:
                assert np.array_equal(executed, teacher)
            want = sim.observe_with_intents(executed).reshape(E * U, *obs.shape[2:])
            assert np.allclose(obs[t].astype(np.float32), want, atol=1e-3)
            epg.observe_executed(executed)
            sim.step(executed)
        channels = obs_channel_names(config)
        intents = [channels.index(name) for name in INTENT_CHANNEL_NAMES]
        assert intents and obs[:, :, intents].astype(np.float32).any()  # the test can fail


def test_epg_plays_on_intents_and_the_student_planner_refuses_them():
    assert evaluate(make_scheduler("epg"), CFG, seeds=[0]).config.obs_intents
    policy = build_student("mlp", student_config(CFG), seed=0).policy
    with pytest.raises(ValueError, match="obs_intents"):
        make_expert(policy, student_config(CFG), ExpertIterationSettings(calib_seeds=(700,)))
    expert = make_expert(policy, student_config(CFG), ExpertIterationSettings(
        expert="epg_rollout", horizon=3, calib_seeds=(700,)))
    data = collect(policy, expert, student_config(CFG), [3], beta=0.0, chunk=CFG.horizon)
    assert data.advantages is not None and data.obs.shape[0] == CFG.n_uavs


def test_a_student_cloned_on_intents_ships_with_them_and_acts_in_turn_order(tmp_path):
    """DAgger from EPG into an MLP student on local intent sharing, shipped by the recipe
    code's ship_run: its card observes the intents, it loads and evaluates in turn order,
    and its card's baselines ran on the same fields (they act for every UAV at once)."""
    run = imitate("mlp", CFG, tmp_path / "run", teacher="epg",
                  settings=DaggerSettings(rounds=1, n_envs=2, chunk=CFG.horizon, burn_in=0,
                                          epochs_first=1, epochs=1), monitor_seeds=[9],
                  log=lambda s: None)
    card = ship_run(run, "mlp_intents", tmp_path / "shipped", eval_seeds=[9000, 9001])
    assert card["scenario"]["config"]["obs_intents"] is True
    assert set(card["baselines"]) == {"epg", "greedy"}
    policy = load_policy(tmp_path / "shipped" / "mlp_intents.zip")
    result = evaluate(policy, CFG.replace(obs_intents=False), seeds=[9000, 9001])
    assert result.config.obs_intents  # the card's observation, declared by the policy
    assert [r.metrics["coverage_ratio"] for r in result.records] == \
        card["coverage"]["per_seed"]
    with pytest.raises(RuntimeError, match="obs_intents"):
        build_student("mlp", student_config(CFG)).env.reset()


# ------------------------------------------------------- labels that respond to the executed
def test_epg_labels_respond_to_what_the_earlier_uav_executed():
    """Two UAVs on the one demanded cell (demand 1): in EPG's own round the first serves and
    the second rests; when the first executes REST instead, the label of the second is SERVE
    (the cell is then uncovered), and the first's label stays EPG's SERVE."""
    sim = hand_sim([(3, 3), (3, 3)], {(3, 3): 1}, obs_intents=True)
    first, second = sim.turn_order()[0]
    epg = EPGScheduler(respond_to_executed=True)
    epg.reset(1, seeds=[0], config=sim.config)
    own = epg.act(None, sim)[0]
    assert (own[first], own[second]) == (SERVE, REST)
    epg.reset(1, seeds=[0], config=sim.config)
    committed = []

    def commit(uavs, choice):
        committed.append(int(uavs[0]))
        return np.where(uavs == first, REST, choice)

    labels = epg.label_in_turns(sim, commit)[0]
    assert committed == [first, second]  # one call per turn position, in the turn order
    assert (labels[first], labels[second]) == (SERVE, SERVE)
    epg.reset(1, seeds=[0], config=sim.config)
    assert np.array_equal(epg.label_in_turns(sim, lambda uavs, choice: choice)[0], own)


@pytest.mark.parametrize("bad", [{"simultaneous": True}, {"decision_order": "raster"},
                                 {"respond_to_executed": 1}])
def test_respond_to_executed_needs_the_turn_order_epg(bad):
    settings = {"respond_to_executed": True, **bad}
    with pytest.raises(ValueError, match="respond_to_executed"):
        EPGScheduler(**settings)


def test_responding_labels_without_intents_are_refused():
    config = student_config(CFG).replace(obs_intents=False)
    policy = build_student("mlp", config, seed=0).policy
    with pytest.raises(ValueError, match="epg-respond"):
        collect(policy, "epg-respond", config, [7], beta=0.0, chunk=CFG.horizon)


def test_responding_labels_replay_from_the_executed_actions():
    """collect with the teacher ``epg-respond``: with beta = 1 (EPG executes) the data are
    those of ``epg``; with beta = 0 each slot's labels are EPG's responses, in turn order, to
    what the students before each UAV executed (replayed from the data's prev)."""
    config = student_config(CFG)
    policy = build_student("mlp", config, seed=0).policy
    seeds, E, U = [7, 8], 2, config.n_uavs
    plain = collect(policy, "epg", config, seeds, beta=1.0, chunk=CFG.horizon)
    same = collect(policy, "epg-respond", config, seeds, beta=1.0, chunk=CFG.horizon)
    assert np.array_equal(plain.labels, same.labels) and np.array_equal(plain.obs, same.obs)
    data = collect(policy, "epg-respond", config, seeds, beta=0.0, chunk=CFG.horizon)
    sim = UAVSim(config, E)
    sim.reset(seeds=seeds)
    epg = EPGScheduler(respond_to_executed=True)
    epg.reset(E, seeds=seeds, config=config)
    prev = data.prev.reshape(E * U, -1).T
    labels = data.labels.reshape(E * U, -1).T
    differs = 0
    for t in range(CFG.horizon - 1):
        executed = prev[t + 1].reshape(E, U)
        want = epg.label_in_turns(sim, lambda uavs, choice, ex=executed: ex[np.arange(E), uavs])
        assert np.array_equal(labels[t], want.ravel())
        differs += int((want != executed).sum())
        epg.observe_executed(executed)
        sim.step(executed)
    assert differs  # the untrained student's actions are not EPG's: the test can fail
