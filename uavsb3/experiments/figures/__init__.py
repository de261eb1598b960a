"""The paper's Fig. 2 / Fig. 3 sweep as independent cells, and the policies it evaluates.

A :class:`Cell` is one method on one scenario (figure -> preset, charging rate k, swarm size
U, horizon, seeds). :func:`run_cell` evaluates it through :func:`uavsb3.evaluate` (the
certified bound through :func:`uavsb3.coverage_upper_bound`, the code path of
``scripts/bound_table.py``) and returns a plain-JSON record; :func:`run_cells` runs a list of
cells locally or as Ray tasks, with a progress bar, keeping every finished cell in its own
cache file so that a crashed sweep resumes where it stopped. :func:`summarise`,
:func:`plot_figure` and :func:`figures_markdown` turn the records into ``results/fig2.csv``,
``results/fig2.png`` and ``results/figures.md`` (``scripts/reproduce.py``).

The package by concern: :mod:`.cells` (the families, cells, their evaluation and cache),
:mod:`.tables` (summary and episode rows, CSV), :mod:`.claims` (the verdicts: paired
differences against EPG, Welch across cells, the IQM / probability-of-improvement aggregate),
:mod:`.report` (figures.md), :mod:`.plots`; and two tables of claim (b):
:mod:`.claims_table` (the dual card against EPG on 24 paired fields a cell,
``results/claims_b.md``) and :mod:`.claims_power` (the fields a ±0.01 interval needs, from
the committed episodes, ``results/claims_power.md``).

Learned methods are *families* (:data:`FAMILIES`): ``mlp_dagger`` (the MLP student cloned
from EPG by DAgger, cards with ``"algo": "maskable_ppo"``), ``mlp_exit`` (that student improved
by expert iteration, :mod:`uavsb3.training.expert_iteration`, with the rollout planner as its
expert; same algo and policy class, its card's ``warm_start`` says ``expert iteration from …``:
the U = 12 cards by imitation of the planner over the current student, the mixed-U cards by
the actor update on the rollout advantages over the ``mlp_dagger`` card, ``update=advantage``
in the card's ``command``), ``dual_dagger`` (the paper's dual CNN-LSTM distilled from that
student by imitation, no RL; its cards say ``"algo": "a2c_lstm"``, the model that holds it),
``dual_exit`` (the dual CNN-LSTM improved from a ``dual_dagger`` or earlier ``dual_exit`` card,
its ``warm_start``, by expert iteration with the rollout planner over the ``mlp_dagger``
student as the expert; every card's ``command`` says ``update=advantage``: A2C's actor update
with the planner's rollout advantages of the candidate actions in place of the TD error and a
KL term to the iteration's starting policy, :mod:`uavsb3.training.rollout_advantage`, so it is
trained by a policy-gradient step, not by imitation; ``"algo": "a2c_lstm"`` too),
``a2c_lstm`` and ``drqn``. All are decentralised (each UAV acts on its own observation), so
all count for the paper's claims about learned policies; claim (b), about the paper's policy,
is counted for every family of the dual CNN-LSTM (:data:`PAPER_POLICY`). A family is a card
``algo`` plus a file-name prefix; its policy for a cell is a *shipped* one: the card that
``policies/manifest.yml`` names for (family, preset, k, U), its zip checked against the
manifest's sha256 (:func:`~uavsb3.schedulers.manifest.manifest_policy`), so a card renamed,
moved or replaced never changes a figure silently. The manifest was written from, and in a
folder without one :func:`~uavsb3.schedulers.card.find_policy` still applies, this rule:

1. only the cards at the top of ``policies/`` count (``policies/compared/``, where a policy
   goes once compared away, is never globbed);
2. the card's ``algo`` is the family's, its file name is ``<prefix>-<preset>…``
   (``a2c_lstm-scratch-paper-uniform-…`` is therefore not the ``a2c_lstm`` row's policy),
   its ``scenario.preset`` and ``scenario.charge_kj`` are the figure's preset and the cell's
   k, and the policy fits the scenario;
3. of several such cards, one trained at the cell's U only comes first (the specialist:
   at U = 12 the U = 12 card), then a mixed-U card (``"train_n_uavs": [4, 8, …, 40]``) whose
   range (smallest to largest) covers the cell's U, then one trained at U = 12 only, then any
   other; ties by file name.

The policy is shared by all UAVs and its observation does not depend on U, so one policy
serves every U. Every cell's record names the file it used (``source``); without a fitting
policy the cell is recorded as skipped, with the reason; no number is made up.

The ``rollout`` row is a *complete-information* method, like EPG: the rollout scheduler
(:class:`~uavsb3.schedulers.rollout.RolloutScheduler`, one-step lookahead with base-policy
rollouts in copies of the simulator; :data:`ROLLOUT` its settings) over the ``mlp_dagger``
card that the MLP student's row uses in the same cell (loaded sampled; without one the cell
is skipped, "no shipped policy", as the learned rows are), its terminal value per kJ measured
on :data:`ROLLOUT` ``calib_seeds`` with :func:`~uavsb3.schedulers.rollout.battery_value_of`.
It reads the simulator, so it is a planner / teacher, never one of the learned decentralised
families: figures.md lists it among the complete-information methods
(:data:`COMPLETE_INFO`), outside claims (a), (b) and (c). It costs tens of times a learned
cell, so :func:`make_cells` makes its cells only at the U of ``rollout_uavs`` (default
U ≤ :data:`ROLLOUT_MAX_U`) and the k of ``rollout_rates`` (default all).
"""

# Every name the single module had is still importable from here; those beyond __all__
# (imported by the CLI, scripts and tests) are marked.
from uavsb3.experiments.figures.cells import (
    CACHE_VERSION,  # noqa: F401
    COMPLETE_INFO,
    FAMILIES,
    FIGURES,
    LEARNED,  # noqa: F401
    METHODS,
    PAPER_POLICY,
    RATES,
    ROLLOUT,
    ROLLOUT_MAX_U,
    UAVS,
    Cell,
    Family,
    make_cells,
    make_rollout,
    rollout_runs,  # noqa: F401
    run_cell,
    run_cells,
)
from uavsb3.experiments.figures.plots import (
    _STYLE,  # noqa: F401
    plot_figure,
)
from uavsb3.experiments.figures.report import (
    _claims_ab,  # noqa: F401
    _symbol,  # noqa: F401
    _table,  # noqa: F401
    figures_markdown,
)
from uavsb3.experiments.figures.tables import (
    episode_rows,  # noqa: F401
    summarise,
    write_csv,
)

__all__ = ["Cell", "Family", "FAMILIES", "PAPER_POLICY", "METHODS", "FIGURES", "RATES", "UAVS",
           "make_cells", "run_cell", "run_cells", "COMPLETE_INFO", "ROLLOUT", "ROLLOUT_MAX_U",
           "make_rollout", "summarise", "write_csv", "plot_figure", "figures_markdown"]
