"""Trajectory replay with stored recurrent states, shared by the recurrent off-policy
algorithms (:class:`~uavsb3.A2CLSTM`, :class:`~uavsb3.DRQN`; paper §V-A/§V-C).

Layout
    ``n_trajectories`` (the paper's ``C``) slots, each holding one trajectory of one sub-env (one
    UAV under parameter sharing) of at most ``max_length`` transitions. Slot ``s`` stores
    ``obs[s, 0..n]`` (``n + 1`` observations: ``obs[s, t + 1]`` is the next observation of
    transition ``t``; at an episode end it is the ``terminal_observation``), per transition
    ``actions``, ``rewards``, ``terminated`` and the *input* recurrent state of step ``t`` (each
    array of ``state_shapes``: the ``(h, c)`` the networks had before reading ``obs[s, t]``;
    zeros at an episode start), and, when the env offers action masks, ``masks[s, 0..n]``: the
    valid actions of every stored observation (those of a terminal observation are unknown --
    the env has already reset -- and are stored as all valid).

    Every sub-env writes into its own current slot; when its episode ends (or the slot is full)
    it moves on to the oldest slot no other sub-env is writing, which is then cleared, so the
    replay is first-in-first-out in whole trajectories. A slot never holds two episodes, so a
    segment drawn inside one slot never crosses an episode boundary. An episode longer than
    ``max_length`` continues in a fresh slot whose first stored state is the carried state.

Pickling
    A replay pickles as its *filled part* only, compressed: each slot's ``lengths[s]``
    transitions (``lengths[s] + 1`` observations and masks), packed slot after slot, their
    bytes grouped by position in an element, in a :func:`numpy.savez_compressed` archive,
    beside the bookkeeping (lengths, slots being written, the next slot). Unpickling
    allocates the full capacity again and puts every stored value back where it was; what
    lay beyond a slot's length (zeros, or a cleared slot's old trajectory) is never read,
    since every write reaches a slot position before its length does, so training
    continues exactly. A replay of which each sub-env has filled one slot pickles to what
    those slots hold, whatever its capacity. Pickles written before 2026-12-24 (every
    array at full capacity) still load.

Sampling
    A segment is ``P`` consecutive transitions ``t0 .. t0 + P - 1`` of one slot plus the next
    observation of the last one, drawn uniformly over every valid ``(slot, t0)`` with
    ``t0 + P <= n``, including slots still being filled (so training can run before a
    1000-slot episode is over: every transition of such a segment, its next observation and its
    stored state already exist).
"""

from __future__ import annotations

import io
from collections.abc import Callable, Sequence
from typing import Any, NamedTuple

import numpy as np
from gymnasium import spaces

__all__ = ["TrajectoryReplayBuffer", "SegmentBatch"]


class SegmentBatch(NamedTuple):
    """``B`` segments of ``P`` transitions, numpy arrays, batch-first.

    :ivar observations: ``(B, P + 1, *obs_shape)``; index ``k + 1`` is the next obs of step k.
    :ivar actions: ``(B, P, *action_shape)``.
    :ivar rewards: ``(B, P)`` float32.
    :ivar terminated: ``(B, P)`` float32, 1 where the step ended the episode *without* a
        bootstrap (true termination; a time-limit truncation keeps 0).
    :ivar states: the stored recurrent states at ``t0``, one array per entry of the buffer's
        ``state_shapes``, each ``(n_layers, B, hidden)``.
    :ivar action_masks: ``(B, P + 1, n_actions)`` bool valid-action masks of the observations,
        or ``None`` when the buffer stores no masks.
    :ivar slots: ``(B,)`` slot of each segment; ``starts``: ``(B,)`` its ``t0``.
    :ivar labels: ``(B, P, *action_shape)`` the stored labels of the transitions (a teacher's
        action at each observation, which may differ from the executed ``actions``), or
        ``None`` when the buffer stores no labels.
    """

    observations: np.ndarray
    actions: np.ndarray
    rewards: np.ndarray
    terminated: np.ndarray
    states: tuple[np.ndarray, ...]
    action_masks: np.ndarray | None
    slots: np.ndarray
    starts: np.ndarray
    labels: np.ndarray | None = None


#: The key of a packed pickle state (:meth:`TrajectoryReplayBuffer.__getstate__`); its value is
#: the layout's version.
_PACKED = "_packed_layout"
_PACKED_VERSION = 1
#: Arrays indexed ``(slot, observation)``: ``lengths[s] + 1`` of them are filled.
_PER_OBSERVATION = ("observations", "action_masks")
#: Arrays indexed ``(slot, transition)``: ``lengths[s]`` of them are filled.
_PER_TRANSITION = ("actions", "rewards", "terminated", "labels")
#: Bookkeeping arrays of one value a slot.
_PER_SLOT = ("lengths", "in_use")


def _shuffle(arr: np.ndarray) -> np.ndarray:
    """The bytes of ``arr`` grouped by their position in an element (``(itemsize, n)``
    uint8): the high bytes of float32 LSTM states and rewards repeat, so deflate then finds
    them (measured: 0.63 of the raw size instead of 0.91 for the states)."""
    size = arr.dtype.itemsize
    return np.ascontiguousarray(np.ascontiguousarray(arr).view(np.uint8).reshape(-1, size).T)


def _unshuffle(data: np.ndarray, dtype: np.dtype, shape: tuple[int, ...]) -> np.ndarray:
    """Inverse of :func:`_shuffle`."""
    return np.ascontiguousarray(data.T).view(dtype).reshape(shape)


def _check_count(name: str, value: object) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 1:
        raise ValueError(f"{name}: expected an integer >= 1, got {value!r}")
    return int(value)


class TrajectoryReplayBuffer:
    """FIFO replay of ``n_trajectories`` trajectories with their recurrent states.

    :param n_trajectories: capacity C, in trajectories (one sub-env's episode each).
    :param max_length: transitions per trajectory slot (the episode horizon T).
    :param observation_space: a ``Box`` observation space.
    :param action_space: the action space.
    :param state_shapes: ``(n_layers, hidden)`` of each stored recurrent state array, e.g.
        the actor's ``h`` and ``c`` then the critic's (A2C-LSTM), or one ``h`` and one ``c``
        (DRQN).
    :param n_envs: number of sub-envs writing into the replay (must be <= ``n_trajectories``).
    :param n_action_masks: number of discrete actions whose masks are stored with every
        observation; ``None``: no masks.
    :param store_labels: also store a *label* per transition (``add(..., labels=...)``): an
        action of the action space that a teacher would take at the observation, kept apart
        from the executed action (DAgger-style demonstrations, :mod:`uavsb3.training.dqfd`);
        False (default): no labels (``labels`` is None).
    :param prefault: touch every page of the arrays now (about 0.3 s per GB with huge pages)
        rather than at the first write of each slot row during collection, where the page
        faults cost about ten times more (measured: ~11 ms per step of 384 sub-envs on the 2-core
        VM); ``False`` leaves unused capacity unmapped (address space, not memory).
    """

    def __init__(self, n_trajectories: int, max_length: int, observation_space: spaces.Space,
                 action_space: spaces.Space, state_shapes: Sequence[tuple[int, int]],
                 n_envs: int, n_action_masks: int | None = None, prefault: bool = True,
                 store_labels: bool = False):
        C = _check_count("n_trajectories", n_trajectories)
        L = _check_count("max_length", max_length)
        self.n_envs = _check_count("n_envs", n_envs)
        if self.n_envs > C:
            raise ValueError(f"buffer_size: expected at least one trajectory slot per sub-env "
                             f"(>= {self.n_envs}), got {C}")
        if not isinstance(observation_space, spaces.Box):
            raise ValueError(f"observation_space: expected a gymnasium Box, got "
                             f"{type(observation_space).__name__}")
        self.n_trajectories, self.max_length = C, L
        self.obs_shape = tuple(observation_space.shape)
        self.action_shape = tuple(action_space.shape or ())
        self.state_shapes = [tuple(int(d) for d in s) for s in state_shapes]
        # np.zeros maps pages lazily (see prefault).
        self.observations = np.zeros((C, L + 1, *self.obs_shape), dtype=observation_space.dtype)
        action_dtype = np.int64 if isinstance(action_space, spaces.Discrete) else np.float32
        self.actions = np.zeros((C, L, *self.action_shape), dtype=action_dtype)
        self.rewards = np.zeros((C, L), dtype=np.float32)
        self.terminated = np.zeros((C, L), dtype=np.float32)
        #: one ``(C, L, n_layers, hidden)`` array per recurrent state
        self.states = [np.zeros((C, L, *shape), dtype=np.float32) for shape in self.state_shapes]
        if not isinstance(store_labels, bool):
            raise ValueError(f"store_labels: expected True or False, got {store_labels!r}")
        #: ``(C, L, *action_shape)`` the stored labels, or None (``store_labels``)
        self.labels = np.zeros_like(self.actions) if store_labels else None
        self.n_action_masks = None if n_action_masks is None else _check_count(
            "n_action_masks", n_action_masks)
        self.action_masks = (None if self.n_action_masks is None
                             else np.ones((C, L + 1, self.n_action_masks), dtype=bool))
        if prefault:
            for arr in (self.observations, self.actions, self.rewards, self.terminated,
                        *self.states):
                arr.fill(0)
        #: transitions stored in each slot
        self.lengths = np.zeros(C, dtype=np.int64)
        #: slot each sub-env is writing, and whether a slot is being written
        self.env_slot = np.arange(self.n_envs, dtype=np.int64)
        self.in_use = np.zeros(C, dtype=bool)
        self.in_use[self.env_slot] = True
        self._next = self.n_envs % C
        #: trajectories whose episode (or slot) has been closed since creation
        self.n_closed = 0

    # ------------------------------------------------------------------ pickling
    def _filled(self) -> tuple[np.ndarray, np.ndarray]:
        """``(C, L + 1)`` filled observation positions and ``(C, L)`` filled transitions."""
        t = np.arange(self.max_length + 1)
        n = self.lengths[:, None]
        return (n > 0) & (t[None, :] <= n), t[None, :-1] < n

    def __getstate__(self) -> dict[str, Any]:
        """The bookkeeping as it is, and the filled part of every array, packed in slot
        order into one :func:`numpy.savez_compressed` archive (see the module docstring)."""
        state = dict(self.__dict__)
        obs_rows, step_rows = self._filled()
        packed: dict[str, np.ndarray] = {}
        layout: dict[str, tuple[tuple[int, ...], str]] = {}
        names = [*_PER_OBSERVATION, *_PER_TRANSITION]
        arrays = {name: state.pop(name) for name in names}
        arrays.update({f"states_{i}": a for i, a in enumerate(state.pop("states"))})
        for name, arr in arrays.items():
            if arr is None:
                continue
            layout[name] = (tuple(arr.shape), arr.dtype.str)
            packed[name] = _shuffle(arr[obs_rows if name in _PER_OBSERVATION else step_rows])
        for name in _PER_SLOT:  # capacity-long, mostly zeros: compressed to almost nothing
            packed[name] = state.pop(name)
        blob = io.BytesIO()
        np.savez_compressed(blob, **packed)
        state[_PACKED] = {"version": _PACKED_VERSION, "layout": layout,
                          "n_states": len(self.states), "npz": blob.getvalue()}
        return state

    def __setstate__(self, state: dict[str, Any]) -> None:
        """Rebuild the arrays at full capacity from :meth:`__getstate__`'s archive; a pickle
        from before the packed layout (the full arrays in the state) loads as it is."""
        state = dict(state)
        packed = state.pop(_PACKED, None)
        if packed is None:
            self.__dict__.update(state)
            return
        if packed.get("version") != _PACKED_VERSION:
            raise ValueError(f"TrajectoryReplayBuffer: packed layout version "
                             f"{packed.get('version')!r}, this uavsb3 reads {_PACKED_VERSION}")
        self.__dict__.update(state)
        arrays: dict[str, np.ndarray | None] = dict.fromkeys(
            (*_PER_OBSERVATION, *_PER_TRANSITION))
        with np.load(io.BytesIO(packed["npz"]), allow_pickle=False) as npz:
            for name in _PER_SLOT:
                setattr(self, name, npz[name])
            obs_rows, step_rows = self._filled()
            for name, (shape, dtype) in packed["layout"].items():
                # Masks of unwritten positions read "valid", as a new buffer's (never read).
                # Every page touched now, as a new buffer's prefault does: a resumed run's
                # collection then writes as fast as the unbroken run's.
                arr = np.empty(shape, dtype=dtype)
                arr.fill(name == "action_masks")
                rows = obs_rows if name in _PER_OBSERVATION else step_rows
                arr[rows] = _unshuffle(npz[name], arr.dtype, (int(rows.sum()), *shape[2:]))
                arrays[name] = arr
        self.states = [arrays.pop(f"states_{i}") for i in range(packed["n_states"])]
        self.__dict__.update(arrays)

    # ------------------------------------------------------------------ writing
    def _allocate(self) -> int:
        for _ in range(self.n_trajectories):
            slot = self._next
            self._next = (self._next + 1) % self.n_trajectories
            if not self.in_use[slot]:
                self.in_use[slot] = True
                self.lengths[slot] = 0
                return slot
        raise RuntimeError("no free trajectory slot (cannot happen with n_envs <= capacity)")

    def _close(self, envs: np.ndarray) -> None:
        """Sub-envs ``envs`` finished their trajectory: each moves on to a fresh slot."""
        envs = np.asarray(envs, dtype=np.int64)
        if envs.size == 0:
            return
        # Release first, then allocate: with capacity == n_envs the released slots are reused.
        self.in_use[self.env_slot[envs]] = False
        self.n_closed += int(envs.size)
        for i in envs:
            self.env_slot[i] = self._allocate()

    def start_new_trajectories(self) -> None:
        """Every sub-env restarts (the env was reset): keep what is stored, open fresh slots
        (a sub-env whose slot is still empty keeps it)."""
        self._close(np.flatnonzero(self.lengths[self.env_slot] > 0))

    def add(self, obs: np.ndarray, next_obs: np.ndarray, actions: np.ndarray,
            rewards: np.ndarray, terminated: np.ndarray, dones: np.ndarray,
            states: Sequence[np.ndarray], action_masks: np.ndarray | None = None,
            next_action_masks: np.ndarray | None = None,
            labels: np.ndarray | None = None) -> None:
        """Store one step of every sub-env.

        :param obs: ``(n_envs, *obs_shape)`` the observations the actions were chosen on. Only
            a slot's first one is written: the others are the previous step's ``next_obs``.
        :param next_obs: ``(n_envs, *obs_shape)`` the next observations (the
            ``terminal_observation`` where the episode ended, not the reset one).
        :param actions: ``(n_envs, *action_shape)``.
        :param rewards: ``(n_envs,)``.
        :param terminated: ``(n_envs,)`` bool, episode ended without bootstrap.
        :param dones: ``(n_envs,)`` bool, episode ended (terminated or truncated).
        :param states: the input recurrent states of this step, one per ``state_shapes``,
            each ``(n_layers, n_envs, hidden)`` (numpy or CPU torch).
        :param action_masks: ``(n_envs, n_actions)`` bool masks of ``obs`` (needed iff the
            buffer stores masks).
        :param next_action_masks: the same for ``next_obs`` (all valid where unknown).
        :param labels: ``(n_envs, *action_shape)`` the labels of this step (only for a buffer
            with ``store_labels``; None there stores the executed ``actions`` as the labels).
        """
        if len(states) != len(self.states):
            raise ValueError(f"states: expected {len(self.states)} arrays, got {len(states)}")
        if (action_masks is None) != (self.action_masks is None):
            raise ValueError("action_masks: the buffer was built "
                             + ("without" if self.action_masks is None else "with")
                             + " masks, so they must " + ("not " if self.action_masks is None
                                                           else "") + "be given")
        if labels is not None and self.labels is None:
            raise ValueError("labels: the buffer was built without store_labels")
        slots, t = self.env_slot, self.lengths[self.env_slot]
        first = np.flatnonzero(t == 0)
        if first.size:
            self.observations[slots[first], 0] = obs[first]
        self.observations[slots, t + 1] = next_obs
        self.actions[slots, t] = np.asarray(actions).reshape(self.n_envs, *self.action_shape)
        if self.labels is not None:
            self.labels[slots, t] = np.asarray(actions if labels is None else labels).reshape(
                self.n_envs, *self.action_shape)
        self.rewards[slots, t] = rewards
        self.terminated[slots, t] = terminated
        for store, state in zip(self.states, states, strict=True):
            store[slots, t] = np.swapaxes(np.asarray(state), 0, 1)
        if self.action_masks is not None:
            self.action_masks[slots, t] = action_masks
            self.action_masks[slots, t + 1] = (True if next_action_masks is None
                                               else next_action_masks)
        self.lengths[slots] = t + 1
        full = self.lengths[slots] >= self.max_length
        self._close(np.flatnonzero(np.asarray(dones, dtype=bool) | full))

    # ------------------------------------------------------------------ reading
    @property
    def n_transitions(self) -> int:
        return int(self.lengths.sum())

    def __len__(self) -> int:
        """Transitions held."""
        return self.n_transitions

    def n_segments(self, length: int) -> int:
        """Number of distinct valid segments of ``length`` transitions."""
        return int(np.maximum(0, self.lengths - length + 1).sum())

    def sample(self, batch_size: int, length: int, rng: np.random.Generator) -> SegmentBatch:
        """``batch_size`` segments of ``length`` transitions, uniform over valid (slot, t0).

        :raises ValueError: when no slot holds ``length`` transitions yet.
        """
        counts = np.maximum(0, self.lengths - length + 1)
        total = counts.sum()
        if total == 0:
            raise ValueError(f"segment_length: no stored trajectory has {length} transitions "
                             f"yet (longest: {int(self.lengths.max())})")
        # Uniform over all valid segments = slot by its segment count, then t0 uniform in it.
        flat = rng.integers(0, total, size=batch_size)
        cum = np.cumsum(counts)
        slots = np.searchsorted(cum, flat, side="right")
        starts = flat - (cum[slots] - counts[slots])
        return self.get_segments(slots, starts, length)

    def get_segments(self, slots: np.ndarray, starts: np.ndarray, length: int) -> SegmentBatch:
        """The segments of ``length`` transitions at ``(slots[i], starts[i])``."""
        steps = starts[:, None] + np.arange(length)[None, :]
        obs_steps = starts[:, None] + np.arange(length + 1)[None, :]
        s = slots[:, None]
        return SegmentBatch(
            observations=self.observations[s, obs_steps],
            actions=self.actions[s, steps],
            rewards=self.rewards[s, steps],
            terminated=self.terminated[s, steps],
            states=tuple(np.ascontiguousarray(np.swapaxes(arr[slots, starts], 0, 1))
                         for arr in self.states),
            action_masks=None if self.action_masks is None else self.action_masks[s, obs_steps],
            slots=slots,
            starts=starts,
            labels=None if self.labels is None else self.labels[s, steps],
        )

    # ------------------------------------------------------------------ combining
    @classmethod
    def concatenate(cls, buffers: Sequence[TrajectoryReplayBuffer]) -> TrajectoryReplayBuffer:
        """One replay holding every non-empty trajectory slot of ``buffers`` (in order), for
        sampling: its capacity is those slots plus one empty slot, which its single writer
        (``n_envs = 1``) would fill next. The buffers must agree on observation, action,
        state and mask shapes and on ``max_length``; the result stores labels when any of
        them does (a buffer without labels contributes its executed actions as labels).

        :raises ValueError: no buffer, or buffers that do not fit together.
        """
        buffers = list(buffers)
        if not buffers or not all(isinstance(b, TrajectoryReplayBuffer) for b in buffers):
            raise ValueError("buffers: expected at least one TrajectoryReplayBuffer")
        first = buffers[0]
        for b in buffers[1:]:
            for name in ("obs_shape", "action_shape", "state_shapes", "max_length",
                         "n_action_masks"):
                if getattr(b, name) != getattr(first, name):
                    raise ValueError(f"buffers: {name} {getattr(b, name)} does not match "
                                     f"{getattr(first, name)}")
            for name in ("observations", "actions"):
                if getattr(b, name).dtype != getattr(first, name).dtype:
                    raise ValueError(f"buffers: {name} of dtype {getattr(b, name).dtype}, "
                                     f"expected {getattr(first, name).dtype}")
        keep = [np.flatnonzero(b.lengths > 0) for b in buffers]
        n = int(sum(len(k) for k in keep))
        has_labels = any(b.labels is not None for b in buffers)
        action_space = (spaces.Discrete(2) if first.actions.dtype == np.int64 else
                        spaces.Box(-np.inf, np.inf, first.action_shape, dtype=np.float32))
        # Built by __init__ (arrays mapped lazily, never touched), then the arrays replaced.
        out = cls(n + 1, first.max_length,
                  spaces.Box(-np.inf, np.inf, first.obs_shape,
                             dtype=first.observations.dtype),
                  action_space, first.state_shapes, 1, first.n_action_masks, prefault=False,
                  store_labels=has_labels)

        def join(get: Callable[[TrajectoryReplayBuffer], np.ndarray],
                 fill: object = 0) -> np.ndarray:
            """The kept slots of every buffer's array ``get(b)``, then one slot of ``fill``."""
            arr = get(first)
            joined = np.empty((n + 1, *arr.shape[1:]), dtype=arr.dtype)
            pos = 0
            for b, k in zip(buffers, keep, strict=True):
                joined[pos:pos + len(k)] = get(b)[k]
                pos += len(k)
            joined[n] = fill
            return joined

        out.observations = join(lambda b: b.observations)
        out.actions = join(lambda b: b.actions)
        out.rewards = join(lambda b: b.rewards)
        out.terminated = join(lambda b: b.terminated)
        out.states = [join(lambda b, i=i: b.states[i]) for i in range(len(first.states))]
        if first.action_masks is not None:
            out.action_masks = join(lambda b: b.action_masks, True)
        if has_labels:
            out.labels = join(lambda b: b.labels if b.labels is not None else b.actions)
        out.lengths = join(lambda b: b.lengths)
        # The single writer's slot is the empty last one; every other slot is closed.
        out.env_slot = np.array([n], dtype=np.int64)
        out.in_use[:] = False
        out.in_use[n] = True
        out._next = 0
        out.n_closed = n
        return out
