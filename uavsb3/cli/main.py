"""The ``uavsb3`` command: one entry point, one subcommand per job (RL Zoo's layout).

``uavsb3 SUB [ARGS]`` runs the function :data:`COMMANDS` names for ``SUB`` with ``ARGS``;
``uavsb3 GROUP SUB [ARGS]`` does the same inside a group (``table``, ``curve``, ``bench``).
Each function is ``main(argv: list[str] | None = None) -> int`` with its own argparse parser,
so ``uavsb3 SUB --help`` is that command's help, and ``scripts/<name>.py`` in a checkout
runs the same function. The registry holds only ``"module:function"`` strings and one line
of help each: nothing is imported until a command runs, so ``uavsb3 --help`` stays fast (no
torch). Also ``python -m uavsb3``.

Examples::

    uavsb3 --help
    uavsb3 train --algo a2c_lstm --n-uavs 12 --timesteps 1200000
    uavsb3 evaluate --scheduler epg --n-uavs 12 --seeds 0-9
    uavsb3 table baseline --seeds 0-9
    uavsb3 bench env --out results/bench_env.md
"""

from __future__ import annotations

import difflib
import importlib
import importlib.util
import sys
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass, field
from importlib.metadata import PackageNotFoundError, version

__all__ = ["COMMANDS", "Command", "Group", "load", "main", "resolve"]

PROG = "uavsb3"


@dataclass(frozen=True)
class Command:
    """One subcommand: where its ``main`` lives and its line in ``uavsb3 --help``.

    :param target: ``"package.module:function"``, imported only when the command runs
    :param script: the checkout script that runs the same function (``scripts/<name>``), or
        None where there is none (``python -m <module>`` then)
    :param help: one line for the listing
    """

    target: str
    script: str | None
    help: str

    @property
    def module(self) -> str:
        return self.target.partition(":")[0]

    @property
    def function(self) -> str:
        return self.target.partition(":")[2] or "main"


@dataclass(frozen=True)
class Group:
    """A subcommand whose first argument picks one of its own :class:`Command`\\ s.

    :param help: a few words on the group (its error messages; the listing names each sub)
    :param commands: sub-choice -> command
    """

    help: str
    commands: dict[str, Command] = field(default_factory=dict)


#: Every subcommand, in the order ``uavsb3 --help`` lists them.
COMMANDS: dict[str, Command | Group] = {
    "train": Command(
        "uavsb3.cli.train:main", "train.py",
        "train one learner on one scenario into a run folder (or --resume one)"),
    "evaluate": Command(
        "uavsb3.cli.evaluate:main", "evaluate.py",
        "evaluate a baseline or a saved / shipped policy through uavsb3.evaluate"),
    "reproduce": Command(
        "uavsb3.cli.reproduce:main", "reproduce.py",
        "the paper's Fig. 2 / Fig. 3 sweep: results/fig*.csv/png, figures.md"),
    "ship": Command(
        "uavsb3.cli.ship_policies:main", "ship_policies.py",
        "train and ship policies: one job per (preset, k, algo), each a zip + card"),
    "ship-run": Command(
        "uavsb3.cli.ship_policy:main", "ship_policy.py",
        "ship one trained run folder as a policy: policies/<name>.zip + its card"),
    "imitate": Command(
        "uavsb3.cli.imitate:main", "imitate.py",
        "clone a teacher (EPG or greedy) into a shared student by DAgger"),
    "exit": Command(
        "uavsb3.cli.exit:main", "expert_iteration.py",
        "expert iteration from the rollout planner into a student; or its table"),
    "finetune": Command(
        "uavsb3.cli.finetune:main", "finetune.py",
        "fine-tune a saved feed-forward clone (an `imitate` run folder) with PPO"),
    "render": Command(
        "uavsb3.cli.render_episode:main", "render_episode.py",
        "write a GIF of one episode under a scheduler"),
    "demo": Command(
        "uavsb3.experiments.demo:main", "demo.py",
        "`make demo`: a short run, the shipped policies beside the baselines, a GIF"),
    "dropout": Command(
        "uavsb3.experiments.dropout:main", "dropout.py",
        "UAV drop-out: shipped policies, EPG and greedy with UAVs failing mid-episode"),
    "torchrl": Command(
        "uavsb3.integrations.torchrl_mappo:main", "train_torchrl.py",
        "MAPPO / IPPO with TorchRL: train (resumable), report beside baselines"),
    "rllib": Command(
        "uavsb3.integrations.rllib:main", "rllib_ppo.py",
        "PPO with RLlib, one policy shared by all UAVs (make install-rllib first)"),
    "expert-agreement": Command(
        "uavsb3.experiments.expert_agreement:main", "expert_agreement.py",
        "how much of the rollout expert's corrections a student takes in"),
    "table": Group(
        "a results table", {
        "baseline": Command(
            "uavsb3.experiments.baseline_table:main", "baseline_table.py",
            "the baselines (EPG, greedy, random, always-serve) beside the bound"),
        "bound": Command(
            "uavsb3.experiments.bound_table:main", "bound_table.py",
            "the certified coverage upper bound of the paper's scenarios"),
        "policy": Command(
            "uavsb3.experiments.policy_table:main", "policy_table.py",
            "one Markdown table of the shipped policies, from their cards"),
        "imitation": Command(
            "uavsb3.experiments.imitation_table:main", "imitation_table.py",
            "imitation run folders beside EPG and greedy on the same seeds"),
        "rollout": Command(
            "uavsb3.experiments.rollout_table:main", "rollout_table.py",
            "the rollout scheduler against EPG and its base policy, paired by field"),
        "paired-vs-epg": Command(
            "uavsb3.experiments.paired_vs_epg:main", "paired_vs_epg.py",
            "shipped policies against EPG, paired on the same fields"),
        "claims": Command(
            "uavsb3.experiments.figures.claims_table:main", "claims_table.py",
            "claim (b) on paired fields: the figure's dual card against EPG, by cell"),
        "claims-power": Command(
            "uavsb3.experiments.figures.claims_power:main", "claims_power.py",
            "how many paired fields claim (b) needs, from the committed sweep"),
        "headline": Command(
            "uavsb3.experiments.headline:main", None,
            "the README's headline table from the cards (--check: fail if it differs)"),
        "rebuild-cost": Command(
            "uavsb3.experiments.rebuild_cost:main", None,
            "the cost of rebuilding a cell from EPG, stage by stage (cost-*.json files)"),
        "rebuild-status": Command(
            "uavsb3.experiments.rebuild_status:main", None,
            "which manifest cards their recipe command made, and each one's command"),
    }),
    "curve": Group(
        "a training curve", {
        "learning": Command(
            "uavsb3.experiments.learning_curve:main", "learning_curve.py",
            "run folders' eval/coverage_ratio by UAV-step, EPG and greedy as lines"),
        "checkpoint": Command(
            "uavsb3.experiments.checkpoint_curve:main", "checkpoint_curve.py",
            "a run's learning curve from its kept checkpoints, evaluated afterwards"),
        "imitation": Command(
            "uavsb3.experiments.imitation_curve:main", "imitation_curve.py",
            "behaviour cloning: each student's coverage and switch accuracy by step"),
        "dqfd": Command(
            "uavsb3.experiments.dqfd_curve:main", "dqfd_curve.py",
            "DRQN from demonstrations (DQfD), from run folders' warm_start.yml"),
    }),
    "bench": Group(
        "a benchmark, measured side by side in one run", {
        "env": Command(
            "uavsb3.experiments.bench_env:main", "bench_env.py",
            "env throughput: PettingZoo, SuperSuit, native VecEnv and core"),
        "train": Command(
            "uavsb3.experiments.bench_train:main", "bench_train.py",
            "A2CLSTM training throughput: the paper's settings beside the fast recipe's"),
        "rollout": Command(
            "uavsb3.experiments.bench_rollout:main", "bench_rollout.py",
            "the rollout planner's labels/s: the reference beside the fast engine"),
        "resume-size": Command(
            "uavsb3.experiments.resume_size:main", "resume_size.py",
            "the size of a DQfD run's resume state, the old layout beside today's"),
        "torchrl": Command(
            "uavsb3.integrations.torchrl_bench:main", None,
            "step rate of the TorchRL faces beside the bare PettingZoo loop"),
    }),
}


def _choices(commands: dict) -> str:
    return ", ".join(commands)


def _leaves(commands: dict[str, Command | Group]) -> list[tuple[str, str]]:
    """``(words, help)`` of every command, a group's as ``GROUP SUB``, in registry order."""
    out = []
    for name, entry in commands.items():
        if isinstance(entry, Group):
            out += [(f"{name} {sub}", command.help) for sub, command in entry.commands.items()]
        else:
            out.append((name, entry.help))
    return out


def _listing(commands: dict[str, Command | Group], prog: str) -> str:
    """One line per command (a group's sub-commands each on their own line)."""
    leaves = _leaves(commands)
    width = max(len(words) for words, _ in leaves) + 2
    lines = [f"usage: {prog} COMMAND [ARGS ...]", "",
             "commands (`" + prog + " COMMAND --help` for each one's options):"]
    lines += [f"  {words:<{width}}{text}" for words, text in leaves]
    return "\n".join(lines)


def _top_help() -> str:
    return (_listing(COMMANDS, PROG) + "\n\noptions:\n  -h, --help  this list\n"
            "  --version   the installed version\n\n"
            "Aliases: uavsb3-train, uavsb3-evaluate, uavsb3-reproduce, uavsb3-ship.")


def _unknown(prog: str, word: str, commands: dict) -> str:
    close = difflib.get_close_matches(word, list(commands), n=1)
    hint = f" (did you mean {close[0]!r}?)" if close else ""
    return (f"{prog}: error: unknown command {word!r}{hint}; choose from: "
            f"{_choices(commands)}")


def resolve(argv: Sequence[str]) -> tuple[list[str], Command | Group | None, list[str]]:
    """The words of ``argv`` naming a command, the entry they reach, and the rest.

    :param argv: the arguments after ``uavsb3``
    :return: ``(names, entry, rest)``; ``entry`` is None when a name is not registered (its
        name is the last of ``names``), a :class:`Group` when ``argv`` stops inside one
    """
    names: list[str] = []
    commands: dict = COMMANDS
    rest = list(argv)
    entry: Command | Group | None = None
    while rest and not rest[0].startswith("-"):
        word = rest.pop(0)
        names.append(word)
        entry = commands.get(word)
        if not isinstance(entry, Group):
            break
        commands = entry.commands
    return names, entry, rest


def load(command: Command, prog: str) -> Callable[[list[str]], int]:
    """The function ``command`` names, imported now.

    :raises SystemExit: (code 2, with the reason on stderr) when its module is not part of
        this installation
    """
    try:
        module = importlib.import_module(command.module)
    except ModuleNotFoundError as err:
        missing = err.name or ""
        if missing == command.module or command.module.startswith(missing + "."):
            print(f"{prog}: error: this installation has no module {command.module!r}, which "
                  "runs this command", file=sys.stderr)
            raise SystemExit(2) from None
        if missing and not missing.startswith("uavsb3") and \
                importlib.util.find_spec(missing.partition(".")[0]) is None:
            # An optional extra (torchrl, ray, ...) that this installation lacks.
            print(f"{prog}: error: needs the package {missing.partition('.')[0]!r}, which is "
                  "not installed (see setup.cfg [options.extras_require])", file=sys.stderr)
            raise SystemExit(2) from None
        raise
    return getattr(module, command.function)


@contextmanager
def _program_name(prog: str) -> Iterator[None]:
    """``sys.argv[0] = prog`` for the call, so a command's argparse says ``usage: uavsb3 SUB``
    (argparse takes its default ``prog`` from there) without each parser knowing its name."""
    saved = sys.argv[0] if sys.argv else None
    if sys.argv:
        sys.argv[0] = prog
    else:
        sys.argv.append(prog)
    try:
        yield
    finally:
        if saved is None:
            sys.argv.pop(0)
        else:
            sys.argv[0] = saved


def main(argv: list[str] | None = None) -> int:
    """Run ``uavsb3 [GROUP] COMMAND [ARGS]``.

    :param argv: the arguments after the program name (default ``sys.argv[1:]``)
    :return: the command's exit code; 0 after a help listing, 2 for an unknown command
    """
    argv = sys.argv[1:] if argv is None else list(argv)
    if argv[:1] == ["--version"]:
        try:
            print(f"{PROG} {version('uavsb3')}")
        except PackageNotFoundError:
            print(f"{PROG} (not installed: run `pip install -e .`)")
        return 0
    names, entry, rest = resolve(argv)
    if not names:
        if rest[:1] in (["-h"], ["--help"]):
            print(_top_help())
            return 0
        if not rest:
            print(_top_help(), file=sys.stderr)
        reason = f"unknown option {rest[0]!r}; " if rest else ""
        print(f"{PROG}: error: {reason}a command is required; choose from: "
              f"{_choices(COMMANDS)}", file=sys.stderr)
        return 2
    prog = " ".join([PROG, *names])
    if entry is None:
        parent = COMMANDS if len(names) == 1 else COMMANDS[names[0]].commands
        print(_unknown(" ".join([PROG, *names[:-1]]), names[-1], parent), file=sys.stderr)
        return 2
    if isinstance(entry, Group):
        if rest[:1] in (["-h"], ["--help"]):
            print(_listing(entry.commands, prog))
            return 0
        print(f"{prog}: error: a sub-command is required; choose from: "
              f"{_choices(entry.commands)}", file=sys.stderr)
        return 2
    run = load(entry, prog)
    with _program_name(prog):
        code = run(rest)
    return 0 if code is None else int(code)


if __name__ == "__main__":
    sys.exit(main())
