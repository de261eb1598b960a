"""The rollout scheduler (uavsb3/schedulers/rollout.py) on hand-built scenarios whose best
action is worked out by hand, and UAVSim.select, the copies it plans on."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest
import torch as th
from helpers import hand_sim

from uavsb3 import ScenarioConfig, evaluate
from uavsb3.core import UAVSim
from uavsb3.core.sim import CHARGE, N_ACTIONS, REST, SERVE
from uavsb3.schedulers.policy import PolicyScheduler
from uavsb3.schedulers.rollout import RolloutScheduler, base_probabilities
from uavsb3.training.warm_start import memory_off


class FixedPolicy(th.nn.Module):
    """A memoryless 'policy' with the same logits for every observation."""

    def __init__(self, logits):
        super().__init__()
        self.register_buffer("fixed", th.as_tensor(logits, dtype=th.float32))

    def get_distribution(self, obs):
        logits = self.fixed.expand(obs.shape[0], N_ACTIONS)
        return SimpleNamespace(distribution=SimpleNamespace(logits=logits))


UNIFORM = np.zeros(N_ACTIONS)


def rest_or_serve(p_serve: float) -> np.ndarray:
    logits = np.full(N_ACTIONS, -1e9)
    logits[REST], logits[SERVE] = np.log(1 - p_serve), np.log(p_serve)
    return logits


def planner(logits, **kw) -> RolloutScheduler:
    kw = {"horizon": 1, "top_k": N_ACTIONS, "p_sure": 1.0, "p_min": 0.0, **kw}
    return RolloutScheduler(PolicyScheduler(FixedPolicy(logits)), **kw)


def snapshot(sim: UAVSim) -> dict[str, np.ndarray]:
    return {name: getattr(sim, name).copy() for name in UAVSim.PER_ENV_ARRAYS}


# ---------------------------------------------------------------- UAVSim.select
def test_select_copies_every_per_env_array_and_nothing_else():
    cfg = ScenarioConfig(grid=(4, 5), n_uavs=2, horizon=6)  # E=3 apart from U and n_cells
    sim = UAVSim(cfg, 3)
    sim.reset(seeds=[0, 1, 2])
    per_env = {name for name, v in vars(sim).items()
               if isinstance(v, np.ndarray) and v.ndim and v.shape[0] == 3}
    assert per_env == set(UAVSim.PER_ENV_ARRAYS)


def test_a_copy_steps_like_its_source_and_leaves_it_alone():
    cfg = ScenarioConfig.preset("paper-uniform", n_uavs=6, horizon=30)
    sim = UAVSim(cfg, 3)
    sim.reset(seeds=[4, 5, 6])
    rng = np.random.default_rng(0)
    for _ in range(5):
        sim.step(rng.integers(0, N_ACTIONS, (3, 6)))
    before = snapshot(sim)
    copy = sim.select([2, 0, 2], copy_rngs=False)
    twin = UAVSim(cfg, 3)
    twin.reset(seeds=[4, 5, 6])
    rng = np.random.default_rng(0)
    for _ in range(5):
        twin.step(rng.integers(0, N_ACTIONS, (3, 6)))
    for _ in range(10):
        a = rng.integers(0, N_ACTIONS, (3, 6))
        got = copy.step(a[[2, 0, 2]])
        want = twin.step(a)
        assert np.array_equal(got.ssl, want.ssl[[2, 0, 2]])
        assert np.array_equal(got.rewards, want.rewards[[2, 0, 2]])
    assert np.array_equal(copy.battery, twin.battery[[2, 0, 2]])
    after = snapshot(sim)
    assert all(np.array_equal(before[k], after[k]) for k in before)
    with pytest.raises(ValueError, match="no generator"):
        copy.reset()
    copy.reset(seeds=[1, 2, 3])  # a seed gives it one


def test_select_refuses_bad_indices():
    sim = hand_sim([(0, 0)])
    with pytest.raises(ValueError, match="envs"):
        sim.select([1])
    with pytest.raises(ValueError, match="envs"):
        sim.select([])


# ---------------------------------------------------------------- the lookahead, by hand
def test_one_uav_serves_when_a_kj_is_worth_less_than_the_cells_it_covers():
    # Centre of a 7x7 grid with d = 1 everywhere: SERVE satisfies the 21 cells of its disk.
    sim = hand_sim([(3, 3)], {(r, c): 1 for r in range(7) for c in range(7)})
    ro = planner(UNIFORM, battery_value=1.0)
    ro.reset(1, seeds=[0])
    assert ro.act(sim.observe(), sim).tolist() == [[SERVE]]
    assert ro.last_improved.tolist() == [[True]]
    # Worth 30 SSL a kJ, the battery is worth more than 21 cells for one slot: it rests.
    ro = planner(UNIFORM, battery_value=30.0)
    ro.reset(1, seeds=[0])
    assert ro.act(sim.observe(), sim).tolist() == [[REST]]


def test_rollout_advantages_by_hand():
    # The lone centre UAV of a 7x7 field with d = 1: SERVE scores 21 cells + c (b - 1 kJ),
    # REST c b; with c = 1 SERVE's advantage over REST is 20, every candidate's is its score
    # minus the candidates' mean (they sum to 0), and nothing else is a candidate.
    sim = hand_sim([(3, 3)], {(r, c): 1 for r in range(7) for c in range(7)})
    ro = planner(UNIFORM, battery_value=1.0)
    ro.reset(1, seeds=[0])
    ro.act(sim.observe(), sim)
    adv = ro.last_advantages[0]
    cand = ~np.isnan(adv)
    assert np.array_equal(cand, sim.action_masks()[0, 0])
    assert adv[SERVE] - adv[REST] == pytest.approx(20.0)
    assert adv[cand].sum() == pytest.approx(0.0, abs=1e-4)
    assert np.nanargmax(adv) == SERVE
    # A sure UAV (no rollout) has no candidates.
    ro = planner(rest_or_serve(0.999), p_sure=0.99, battery_value=1.0)
    ro.reset(1, seeds=[0])
    ro.act(sim.observe(), sim)
    assert np.isnan(ro.last_advantages).all()


def test_a_uav_on_a_free_station_charges_when_its_battery_is_dear():
    sim = hand_sim([(0, 0)], {(3, 3): 1}, battery=0.5)  # station (0, 0) with 2 slots
    ro = planner(UNIFORM, battery_value=1.0)
    ro.reset(1, seeds=[0])
    assert ro.act(sim.observe(), sim).tolist() == [[CHARGE]]


def test_the_planner_never_writes_to_the_simulator():
    cfg = ScenarioConfig.preset("paper-uniform", n_uavs=5, horizon=40)
    sim = UAVSim(cfg, 2)
    sim.reset(seeds=[1, 2])
    ro = planner(UNIFORM, horizon=5, battery_value=2.0)
    ro.reset(2, seeds=[1, 2])
    before = snapshot(sim)
    ro.act(sim.observe(), sim)
    after = snapshot(sim)
    assert all(np.array_equal(before[k], after[k]) for k in before)
    assert ro.stats.rollouts > 0 and ro.stats.sim_slots == 5 * ro.stats.rollouts


def _servers_per_slot(mode: str, slots: int = 60) -> list[int]:
    """Two UAVs on the centre of a 3x3 grid with d = 1: one server satisfies all 9 cells."""
    sim = hand_sim([(1, 1), (1, 1)], {(r, c): 1 for r in range(3) for c in range(3)},
                   grid=(3, 3), horizon=slots)
    ro = planner(rest_or_serve(0.6), battery_value=1.0, top_k=2, mode=mode)
    ro.reset(1, seeds=[3])
    served = []
    for _ in range(slots):
        served.append(int(sim.step(ro.act(sim.observe(), sim)).served.sum()))
    return served


def test_sequential_improvement_puts_exactly_one_server_on_the_field():
    # In turn order: the first UAV, against the other's base SERVE, rests (saves 1 kJ) or,
    # against its REST, serves; the second answers the first's improved action.
    assert set(_servers_per_slot("sequential")) == {1}


def test_independent_improvement_miscoordinates_when_both_base_draws_serve():
    # Each UAV best-responds to the other's *base* draw: both draws SERVE (p = 0.36 a slot)
    # make both rest, both REST make both serve.
    served = _servers_per_slot("independent")
    assert 0 in served and 2 in served and 1 in served


def test_target_distribution_sharpens_the_chosen_action_only_where_a_rollout_ran():
    sim = hand_sim([(3, 3), (0, 0)], {(3, 3): 1}, battery=0.5)
    logits = np.log(np.array([0.5, 0.48] + [0.02 / 9] * 9))
    ro = planner(logits, p_sure=0.5, top_k=2, sharpen=0.1)
    ro.reset(1, seeds=[0])
    actions = ro.act(sim.observe(), sim)
    target = np.exp(ro.last_logits)
    assert np.allclose(target.sum(1), 1.0, atol=1e-5)
    p = base_probabilities(ro.base.policy, sim.observe(), sim.action_masks())[0]
    for u in range(2):
        if ro.last_improved[0, u]:
            assert target[u].argmax() == actions[0, u]
            assert target[u, actions[0, u]] >= 0.9
        else:
            assert np.allclose(target[u], p[u], atol=1e-5)


def test_same_seeds_same_episodes_and_refuses_what_it_cannot_plan_with():
    cfg = ScenarioConfig.preset("paper-uniform", n_uavs=4, horizon=20)
    runs = [evaluate(planner(UNIFORM, horizon=3, top_k=3, p_sure=0.5, battery_value=5.0),
                     cfg, [7, 8]).values("coverage_ratio") for _ in range(2)]
    assert np.array_equal(runs[0], runs[1])
    with pytest.raises(ValueError, match="base"):
        RolloutScheduler(object())
    with pytest.raises(ValueError, match="top_k"):
        planner(UNIFORM, top_k=1)
    with pytest.raises(ValueError, match="mode"):
        planner(UNIFORM, mode="joint")
    with pytest.raises(ValueError, match="n_rollouts"):
        planner(UNIFORM, n_rollouts=0)
    ro = planner(UNIFORM)
    ro.reset(1)
    sim = hand_sim([(0, 0)])
    with pytest.raises(ValueError, match="full_state"):
        ro.act(sim.observe(), None)


def test_a_candidates_score_is_the_mean_of_its_rollouts_each_with_its_own_crn():
    cfg = ScenarioConfig.preset("paper-uniform", n_uavs=4, horizon=30)
    sim = UAVSim(cfg, 2)
    sim.reset(seeds=[3, 4])
    envs, uavs = np.array([0, 0, 1, 1]), np.array([0, 0, 2, 2])
    acts = np.array([REST, SERVE, REST, SERVE])
    actions = np.full((2, 4), SERVE)
    crn = np.random.default_rng(0).random((3, 2, 5, 4))
    # max_batch 5 splits the 12 rollouts across batches and repeats.
    three = planner(UNIFORM, horizon=6, n_rollouts=3, max_batch=5, battery_value=2.0)
    one = planner(UNIFORM, horizon=6, battery_value=2.0)
    each = [one._score(sim, actions, envs, uavs, acts, crn[r:r + 1], 6) for r in range(3)]
    assert np.allclose(three._score(sim, actions, envs, uavs, acts, crn, 6),
                       np.mean(each, axis=0))
    assert not np.allclose(each[0], each[1])  # the repeats do differ
    # In act, every candidate is rolled out n_rollouts times.
    runs = []
    for n in (1, 2):
        ro = planner(UNIFORM, horizon=4, top_k=3, p_sure=0.5, n_rollouts=n)
        ro.reset(2, seeds=[3, 4])
        ro.act(sim.observe(), sim)
        runs.append(ro)
    assert runs[1].stats.rollouts == 2 * runs[0].stats.rollouts


def test_greedy_rollouts_follow_the_bases_top_action_and_have_no_noise():
    # The lone centre UAV of a 7x7 field with d = 1 a slot (21 cells in its disk), a base
    # that serves with p = 0.6: greedily it serves every slot after the first, so over H = 3
    # the candidate REST scores 0 + 21 + 21 and SERVE 21 + 21 + 21, whatever the uniforms.
    sim = hand_sim([(3, 3)], {(r, c): 1 for r in range(7) for c in range(7)})
    ro = planner(rest_or_serve(0.6), horizon=3, greedy_rollouts=True, battery_value=0.0)
    envs, uavs, acts = np.zeros(2, int), np.zeros(2, int), np.array([REST, SERVE])
    crn = [np.random.default_rng(s).random((1, 1, 2, 1)) for s in (0, 1)]
    scores = [ro._score(sim, np.array([[REST]]), envs, uavs, acts, c, 3) for c in crn]
    assert np.array_equal(scores[0], scores[1])
    assert scores[0].tolist() == pytest.approx([42.0, 63.0])
    with pytest.raises(ValueError, match="greedy_rollouts"):
        planner(UNIFORM, greedy_rollouts="yes")
    with pytest.raises(ValueError, match="n_rollouts must be 1"):
        planner(UNIFORM, greedy_rollouts=True, n_rollouts=4)


def test_a_recurrent_base_must_have_its_memory_off():
    from uavsb3.training.imitation import build_student, student_config

    cfg = student_config(ScenarioConfig.preset("paper-uniform", n_uavs=2, horizon=10))
    policy = build_student("dual", cfg).policy
    with pytest.raises(ValueError, match="memory"):
        RolloutScheduler(PolicyScheduler(policy))
    memory_off(policy)
    RolloutScheduler(PolicyScheduler(policy))  # accepted


# ---------------------------------------------------------------- the learned terminal value
def test_discounted_returns_by_hand():
    from uavsb3.training.rollout_value import discounted_returns

    got = discounted_returns(np.array([[1.0, 2.0, 4.0]]), 0.5)
    assert got.tolist() == [[1 + 0.5 * 2 + 0.25 * 4, 2 + 0.5 * 4, 4.0]]


def test_team_value_is_the_sum_of_per_uav_values_and_plans_as_a_value_fn():
    from uavsb3.training.rollout_value import fit_team_value

    cfg = ScenarioConfig.preset("paper-uniform", n_uavs=3, horizon=40, grid=(6, 6),
                                n_stations=2)
    base = PolicyScheduler(FixedPolicy(UNIFORM))
    lines = []
    value = fit_team_value(base, cfg, [1, 2], epochs=2, log=lines.append)
    assert len(lines) == 2 and "rmse" in lines[0]
    sim = UAVSim(cfg, 2)
    sim.reset(seeds=[5, 6])
    obs = th.as_tensor(sim.observe().reshape(6, *sim.observe().shape[2:]))
    with th.no_grad():
        per_uav = value.per_uav(obs).numpy().reshape(2, 3).sum(1)
    assert np.allclose(value(sim), per_uav, rtol=1e-5)
    ro = planner(UNIFORM, horizon=3, battery_value=0.0, value_fn=value)
    ro.reset(2, seeds=[5, 6])
    assert ro.act(sim.observe(), sim).shape == (2, 3)


def test_max_improved_caps_the_uavs_given_rollouts_per_env_and_slot():
    # Every UAV is uncertain under the uniform base; a cap of 2 of 5 gives exactly 2 per env
    # each slot, a different pair over time, and the rest keep the base target.
    cfg = ScenarioConfig.preset("paper-uniform", n_uavs=5, horizon=12)
    sim = UAVSim(cfg, 3)
    sim.reset(seeds=[1, 2, 3])
    ro = planner(UNIFORM, horizon=2, top_k=3, p_sure=0.5, max_improved=2)
    ro.reset(3, seeds=[1, 2, 3])
    chosen = np.zeros((3, 5), dtype=int)
    for _ in range(8):
        obs = sim.observe()
        p = base_probabilities(ro.base.policy, obs, sim.action_masks()).reshape(15, -1)
        sim.step(ro.act(obs, sim))
        assert ro.last_improved.sum(axis=1).tolist() == [2, 2, 2]
        chosen += ro.last_improved
        kept = ~ro.last_improved.reshape(-1)
        assert np.allclose(np.exp(ro.last_logits[kept]), p[kept], atol=1e-5)
    assert (chosen > 0).sum() > 6  # drawn at random, not always the same two
    assert ro.stats.rollouts == 8 * 3 * 2 * 3  # slots x envs x cap x top_k
    uncapped = planner(UNIFORM, horizon=2, top_k=3, p_sure=0.5)
    uncapped.reset(3, seeds=[1, 2, 3])
    uncapped.act(sim.observe(), sim)
    assert uncapped.last_improved.all()
    with pytest.raises(ValueError, match="max_improved"):
        planner(UNIFORM, max_improved=-1)
    with pytest.raises(ValueError, match="max_improved"):
        planner(UNIFORM, max_improved=1.5)


class ConstantHint:
    """A hint that always proposes ``action`` and records what it is told was executed."""

    def __init__(self, action: int) -> None:
        self.action, self.told = action, []

    def reset(self, n_envs, seeds=None, config=None):
        self.n_envs = n_envs

    def act(self, obs, full_state):
        return np.full((full_state.n_envs, full_state.n_uavs), self.action)

    def observe_executed(self, actions):
        self.told.append(np.array(actions))


def test_a_hint_gets_rollouts_where_the_sure_base_would_not_try_it():
    # The lone centre UAV of a 7x7 field with d = 1, a base sure to REST (p_sure 0.99): no
    # rollout runs. A hint of SERVE gives it both candidates, and SERVE's 21 cells beat REST's
    # kJ (c = 1), so it serves; only REST and SERVE are candidates; the hint is told.
    sim = hand_sim([(3, 3)], {(r, c): 1 for r in range(7) for c in range(7)})
    sure = planner(rest_or_serve(0.001), p_sure=0.99, battery_value=1.0)
    sure.reset(1, seeds=[0])
    assert sure.act(sim.observe(), sim).tolist() == [[REST]]
    hint = ConstantHint(SERVE)
    ro = planner(rest_or_serve(0.001), p_sure=0.99, battery_value=1.0, hint=hint)
    ro.reset(1, seeds=[0])
    assert ro.act(sim.observe(), sim).tolist() == [[SERVE]]
    assert ro.last_improved.tolist() == [[True]]
    cand = ~np.isnan(ro.last_advantages[0])
    assert np.flatnonzero(cand).tolist() == [REST, SERVE]
    assert (ro.stats.hinted, ro.stats.hint_taken) == (1, 1)
    assert [t.tolist() for t in hint.told] == [[[SERVE]]]


def test_a_hint_that_agrees_with_the_base_changes_nothing():
    sim = hand_sim([(3, 3)], {(r, c): 1 for r in range(7) for c in range(7)})
    ro = planner(rest_or_serve(0.001), p_sure=0.99, battery_value=1.0, hint=ConstantHint(REST))
    ro.reset(1, seeds=[0])
    assert ro.act(sim.observe(), sim).tolist() == [[REST]]
    assert not ro.last_improved.any() and np.isnan(ro.last_advantages).all()
    assert ro.stats.hinted == 0
    with pytest.raises(ValueError, match="hint"):
        planner(UNIFORM, hint="epg")


# ---------------------------------------------------------------- the fast engine
def _mlp_base(cfg: ScenarioConfig, seed: int = 0) -> PolicyScheduler:
    """A randomly initialised MLP student (sb3-contrib's maskable actor-critic): uncertain
    almost everywhere, so every UAV gets candidates."""
    from uavsb3.training.imitation import build_student

    return PolicyScheduler(build_student("mlp", cfg, seed=seed).policy, deterministic=False)


def _labels(ro: RolloutScheduler, cfg: ScenarioConfig, seeds: list[int], slots: int
            ) -> list[tuple[np.ndarray, ...]]:
    """Every slot's actions, target logits, advantages and improved UAVs, the planner
    executing its own choices on ``seeds``."""
    sim = UAVSim(cfg, len(seeds))
    sim.reset(seeds=seeds)
    ro.reset(len(seeds), seeds=seeds, config=cfg)
    out = []
    for _ in range(slots):
        actions = ro.act(sim.observe(), sim)
        out.append((actions, ro.last_logits, ro.last_advantages, ro.last_improved))
        sim.step(actions)
    return out


def _assert_same_labels(a: list[tuple[np.ndarray, ...]], b: list[tuple[np.ndarray, ...]]):
    assert len(a) == len(b)
    for slot_a, slot_b in zip(a, b):
        for x, y in zip(slot_a, slot_b):
            assert np.array_equal(x, y, equal_nan=True)


def _shipped_clone() -> tuple[object, ScenarioConfig]:
    """The MLP clone today's uniform U = 12 teacher plans over, and its scenario."""
    from uavsb3.algorithms.registry import algo_class
    from uavsb3.schedulers.card import read_card, with_card_observation
    from uavsb3.training.imitation import student_config

    path = "policies/mlp_dagger-paper-uniform-U12-k1.zip"
    card = read_card(path)
    cfg = with_card_observation(card, student_config(
        ScenarioConfig.preset("paper-uniform", n_uavs=12, charge_kj=1.0)))
    return algo_class(card["algo"]).load(path, device="cpu").policy, cfg


def test_fast_probabilities_are_the_base_probabilities_bit_for_bit():
    from uavsb3.schedulers.rollout import _fast_probabilities, _padded_probabilities

    policy, cfg = _shipped_clone()
    sim = UAVSim(cfg, 16)
    sim.reset(seeds=list(range(16)))
    rng = np.random.default_rng(1)
    for step in range(6):
        obs, masks = sim.observe(), sim.action_masks()
        want = base_probabilities(policy, obs, masks).reshape(-1, N_ACTIONS)
        rows, row_masks = obs.reshape(-1, *obs.shape[2:]), masks.reshape(-1, N_ACTIONS)
        assert np.array_equal(_fast_probabilities(policy, rows, row_masks), want)
        # A few rows alone (padded to a matrix product) give what they give in the batch.
        n = 1 + step
        assert np.array_equal(_padded_probabilities(policy, rows[:n], row_masks[:n]),
                              want[:n])
        sim.step(rng.integers(0, N_ACTIONS, (16, 12)))
    # A random student of the other kind (SB3's maskable actor-critic too), and a policy
    # of no known kind, which goes through base_probabilities.
    student = _mlp_base(student_config_for_tests()).policy
    small = sim.observe()[:4, :6]
    small_masks = sim.action_masks()[:4, :6]
    assert np.array_equal(
        _fast_probabilities(student, small.reshape(24, *small.shape[2:]), small_masks),
        base_probabilities(student, small, small_masks).reshape(24, N_ACTIONS))
    fixed = FixedPolicy(np.log(np.arange(1, N_ACTIONS + 1)))
    assert np.array_equal(_fast_probabilities(fixed, rows, row_masks),
                          base_probabilities(fixed, rows, row_masks))


def student_config_for_tests() -> ScenarioConfig:
    from uavsb3.training.imitation import student_config

    return student_config(ScenarioConfig.preset("paper-uniform", n_uavs=6, horizon=30))


FAST_CASES = {
    "independent": {},
    "sequential": {"mode": "sequential"},
    "two rollouts, batches of 7": {"n_rollouts": 2, "max_batch": 7},
    "greedy, capped": {"greedy_rollouts": True, "max_improved": 2},
    "hinted, learned value": {"hint": "rest", "value_fn": "battery"},
    "batches of 2": {"max_batch": 2},
    "observing neighbours, own action": {"config": {"obs_neighbours": True,
                                                    "obs_own_action": True}},
}


@pytest.mark.parametrize("case", list(FAST_CASES))
def test_the_fast_engine_gives_the_reference_labels(case):
    # Same seeds, same labels: every slot's actions, targets, advantages and improved UAVs,
    # on a trajectory the planner executes (a difference would send them apart).
    from uavsb3.training.imitation import student_config

    kw = {"horizon": 5, "top_k": 3, "p_sure": 0.6, "battery_value": 2.0, "seed": 4,
          **FAST_CASES[case]}
    cfg = student_config(ScenarioConfig.preset("paper-uniform", n_uavs=6, horizon=30,
                                               **kw.pop("config", {})))
    runs, stats = [], []
    for engine in ("reference", "fast"):
        args = dict(kw)
        if args.get("hint") == "rest":
            args["hint"] = ConstantHint(REST)
        if args.get("value_fn") == "battery":
            args["value_fn"] = lambda roll: roll.battery.sum(axis=1) ** 0.5
        ro = RolloutScheduler(_mlp_base(cfg), engine=engine, **args)
        runs.append(_labels(ro, cfg, [11, 12, 13], 6))
        stats.append(ro.stats)
    _assert_same_labels(*runs)
    ref, fast = stats
    for name in ("decisions", "improved", "changed", "rollouts", "sim_slots", "per_slot"):
        assert getattr(ref, name) == getattr(fast, name), name
    assert ref.improved > 0
    # The reference computes every rollout in full. The fast engine's saving depends on the
    # base (a random one seldom draws among its top 3, so its base rollouts are mostly extra
    # copies) and on the batches (one of 2 copies shares nothing): it is checked on the
    # shipped teacher below.
    assert ref.copy_slots == ref.sim_slots and ref.policy_rows == ref.sim_slots * 6 * 4 / 5


def test_the_fast_engine_on_the_shipped_teacher_gives_its_labels():
    # Today's uniform U = 12, k = 1 teacher: H 20, top 4 below 0.97 over the MLP clone,
    # EPG's hint, on two fields for three slots.
    from uavsb3.training.expert_iteration import ExpertIterationSettings, make_expert

    policy, cfg = _shipped_clone()
    settings = ExpertIterationSettings(hint="epg", battery_value=11.8)
    runs, stats = [], []
    for engine in ("reference", "fast"):
        ro = make_expert(policy, cfg, settings)
        ro.engine = engine
        runs.append(_labels(ro, cfg, [9000, 9001], 3))
        stats.append(ro.stats)
    _assert_same_labels(*runs)
    assert all(slot[3].any() for slot in runs[0])  # rollouts ran every slot
    ref, fast = stats
    assert ref.sim_slots == fast.sim_slots == ref.copy_slots
    # The candidates that are their UAV's base draw share one rollout an env, and the rows
    # a copy has in common with it are not evaluated again.
    assert fast.copy_slots < 0.9 * ref.copy_slots and fast.policy_rows < 0.8 * ref.policy_rows


def test_torch_threads_are_restored_and_change_no_label():
    cfg = ScenarioConfig.preset("paper-uniform", n_uavs=4, horizon=20)
    before = th.get_num_threads()
    th.set_num_threads(2)
    try:
        runs = []
        for threads in (None, 1, 2):
            ro = planner(UNIFORM, horizon=3, top_k=3, p_sure=0.5, battery_value=5.0,
                         torch_threads=threads)
            runs.append(_labels(ro, cfg, [7, 8], 3))
            assert th.get_num_threads() == 2
        _assert_same_labels(runs[0], runs[1])
        _assert_same_labels(runs[0], runs[2])
    finally:
        th.set_num_threads(before)
    with pytest.raises(ValueError, match="torch_threads"):
        planner(UNIFORM, torch_threads=0)
    with pytest.raises(ValueError, match="torch_threads"):
        planner(UNIFORM, torch_threads=True)
    with pytest.raises(ValueError, match="engine"):
        planner(UNIFORM, engine="gpu")


@pytest.mark.parametrize("options", [{}, {"obs_neighbours": True}, {"obs_own_action": True},
                                     {"failures": {"at_slot": 2, "fraction": 0.5}}])
def test_distinct_rows_are_the_rows_of_distinct_observation_and_mask(options):
    # Copies of two envs driven apart by different actions of one UAV: the fast engine
    # evaluates one row of every group of equal keys, so every row of a group must have
    # its representative's observation and mask, and rows that are equal must mostly
    # share a group (the copies' saving).
    from uavsb3.schedulers.rollout import _distinct_rows, _row_keys

    cfg = ScenarioConfig.preset("paper-uniform", n_uavs=8, horizon=40, **options)
    sim = UAVSim(cfg, 2)
    sim.reset(seeds=[5, 6])
    rng = np.random.default_rng(2)
    roll = sim.select(np.repeat([0, 1], 6), copy_rngs=False)
    for step in range(4):
        actions = np.repeat(rng.integers(0, N_ACTIONS, (2, 1, 8)), 6, axis=1).reshape(12, 8)
        if step < 2:  # copies 1-5 of each env: UAV 0 (and 1) does something else
            actions[1:6, 0] = rng.integers(0, N_ACTIONS, 5)
            actions[7:12, 1] = rng.integers(0, N_ACTIONS, 5)
        roll.step(actions)
    first, inverse = _distinct_rows(_row_keys(roll))
    flat = np.concatenate([roll.observe().reshape(96, -1),
                           roll.action_masks().reshape(96, -1)], axis=1)
    assert np.array_equal(flat[first[inverse]], flat)
    assert np.array_equal(inverse[first], np.arange(first.size))
    n_equal_rows = np.unique(flat, axis=0).shape[0]
    assert first.size >= n_equal_rows and first.size <= 1.2 * n_equal_rows
    assert first.size < 0.8 * 96  # the copies share rows
    assert n_equal_rows > 12  # and did drift apart


def test_distinct_rows_keep_rows_apart_whose_hashes_collide(monkeypatch):
    from uavsb3.schedulers import rollout

    keys = np.array([[1, 2], [3, 4], [1, 2], [5, 6]], dtype=np.int64)
    # Every row one hash: the check against each row's representative keeps them apart.
    monkeypatch.setattr(rollout, "_hash_multipliers",
                        lambda m: np.zeros(m, dtype=np.uint64))
    first, inverse = rollout._distinct_rows(keys)
    assert np.array_equal(keys[first[inverse]], keys)
    assert first.size == 3


@pytest.mark.parametrize("options", [{}, {"obs_neighbours": True, "obs_own_action": True},
                                     {"failures": {"at_slot": 3, "fraction": 0.5},
                                      "station_shaping": 0.1}])
def test_what_the_fast_engine_asks_of_the_simulator_is_what_it_would_get(options):
    # The fast engine steps its copies without the per-UAV rewards and observes a few rows
    # of them: the state, the SSL and those rows are those of a full step and observation.
    rewards = {k: options.pop(k) for k in ("station_shaping",) if k in options}
    cfg = ScenarioConfig.preset("paper-uniform", n_uavs=8, horizon=30, rewards=rewards,
                                **options)
    full, lean = UAVSim(cfg, 3), UAVSim(cfg, 3)
    full.reset(seeds=[1, 2, 3])
    lean.reset(seeds=[1, 2, 3])
    rng = np.random.default_rng(3)
    for _ in range(12):
        masks = full.action_masks()
        # Charging often, so that UAVs contend for a station's slots.
        actions = np.where(rng.random((3, 8)) < 0.4, CHARGE, rng.integers(0, N_ACTIONS, (3, 8)))
        actions = np.where(np.take_along_axis(masks, actions[..., None], -1)[..., 0],
                           actions, REST)
        a, b = full.step(actions), lean.step(actions, rewards=False)
        assert b.rewards is None and a.rewards is not None
        for name in ("ssl", "z", "truncated", "served", "charged", "moved", "no_energy",
                     "off_grid", "charge_fail"):
            assert np.array_equal(getattr(a, name), getattr(b, name)), name
        for name in UAVSim.PER_ENV_ARRAYS:
            assert np.array_equal(getattr(full, name), getattr(lean, name)), name
        envs, uavs = rng.integers(0, 3, 10), rng.integers(0, 8, 10)
        assert np.array_equal(lean.observe(rows=(envs, uavs)), full.observe()[envs, uavs])
        assert np.array_equal(lean.action_masks(rows=(envs, uavs)),
                              full.action_masks()[envs, uavs])
    assert full.action_counts[:, 2].sum() > 0  # some charged
    with pytest.raises(ValueError, match="rows"):
        full.observe(rows=(np.arange(2), np.arange(3)))
