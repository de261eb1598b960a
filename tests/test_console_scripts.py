"""The commands ``pip install`` puts on PATH (setup.cfg ``[options.entry_points]``): ``uavsb3``
with its subcommands (:mod:`uavsb3.cli.main`, also ``python -m uavsb3``) and the aliases
``uavsb3-train`` ... ``uavsb3-ship``. Each is an installed console script that resolves to its
package ``main`` and answers ``--help``; ``scripts/<name>.py`` runs the same function from a
checkout."""

from __future__ import annotations

import importlib
import importlib.metadata
import importlib.util
import os
import runpy
import subprocess
import sys
from pathlib import Path

import pytest

from uavsb3.cli import main as cli_main
from uavsb3.cli.main import COMMANDS, Command, Group

ROOT = Path(__file__).resolve().parents[1]

#: alias command -> (module of its main, the checkout script that wraps it)
ALIASES = {
    "uavsb3-train": ("uavsb3.cli.train", "train.py"),
    "uavsb3-evaluate": ("uavsb3.cli.evaluate", "evaluate.py"),
    "uavsb3-reproduce": ("uavsb3.cli.reproduce", "reproduce.py"),
    "uavsb3-ship": ("uavsb3.cli.ship_policies", "ship_policies.py"),
}

#: Registered commands whose module another change is still writing: their tests skip, naming
#: the module, until it exists (a module that exists must answer; one not listed here must
#: exist).
PENDING = {"uavsb3.integrations.torchrl_bench"}
#: Commands whose parser names itself (``ArgumentParser(prog=...)``), so their usage line says
#: that name instead of ``uavsb3 SUB``; the rest take the name the registry gives them.
OWN_PROG = {"uavsb3.experiments.headline", "uavsb3.integrations.torchrl_mappo",
            "uavsb3.integrations.torchrl_bench"}
#: Optional extras a command may need; without them the command is skipped, not failed.
EXTRAS = {"uavsb3.integrations.torchrl_mappo": "torchrl",
          "uavsb3.integrations.torchrl_bench": "torchrl"}


def _subcommands() -> list[tuple[tuple[str, ...], Command]]:
    out = []
    for name, entry in COMMANDS.items():
        if isinstance(entry, Group):
            out += [((name, sub), command) for sub, command in entry.commands.items()]
        else:
            out.append(((name,), entry))
    return out


SUBCOMMANDS = _subcommands()
IDS = [" ".join(words) for words, _ in SUBCOMMANDS]


def _exists(module: str) -> bool:
    return importlib.util.find_spec(module) is not None


def _needs(command: Command) -> None:
    if command.module in PENDING and not _exists(command.module):
        pytest.skip(f"{command.module} is not written yet (registered lazily)")
    extra = EXTRAS.get(command.module)
    if extra and importlib.util.find_spec(extra) is None:
        pytest.skip(f"{command.module} needs the optional package {extra}")


def _usage(words: tuple[str, ...], command: Command) -> str:
    """How the command's help must start."""
    return "usage: " if command.module in OWN_PROG else f"usage: uavsb3 {' '.join(words)} [-h]"


def _entry_point(name: str) -> importlib.metadata.EntryPoint:
    found = [ep for ep in importlib.metadata.entry_points(group="console_scripts")
             if ep.name == name]
    assert len(found) == 1, (f"{name}: {len(found)} console_scripts entry points (run "
                             "`pip install -e .` after editing setup.cfg)")
    return found[0]


def _executable(name: str) -> Path:
    folder = Path(sys.executable).parent
    for candidate in (folder / name, folder / f"{name}.exe"):
        if candidate.is_file():
            return candidate
    pytest.fail(f"{name}: not installed beside {sys.executable} (run `pip install -e .`)")


def _run(argv: list[str], cwd: Path) -> subprocess.CompletedProcess:
    env = {**os.environ, "COLUMNS": "100"}
    return subprocess.run(argv, capture_output=True, text=True, cwd=cwd, env=env, timeout=300)


# --- the registry ------------------------------------------------------------------------


def test_registry_lists_every_top_level_script():
    """Each ``scripts/*.py`` that is a command is reachable as ``uavsb3 ...``, and each
    registered command names its checkout script."""
    registered = {command.script for _, command in SUBCOMMANDS}
    scripts = {p.name for p in (ROOT / "scripts").glob("*.py")}
    unregistered = scripts - registered
    assert unregistered == set(), f"scripts with no uavsb3 subcommand: {sorted(unregistered)}"
    for words, command in SUBCOMMANDS:
        assert ":" in command.target and command.module.startswith("uavsb3."), words
        # One line of the listing each, within 100 columns beside the widest name.
        assert command.help and "\n" not in command.help and len(command.help) <= 76, words


@pytest.mark.parametrize("words,command", SUBCOMMANDS, ids=IDS)
def test_registered_function_exists_and_is_the_scripts_main(words, command):
    """The target imports and is a function; its checkout script, where it exists, runs that
    very function (so ``python scripts/x.py`` and ``uavsb3 ...`` cannot drift apart)."""
    if command.module not in PENDING:
        assert _exists(command.module), f"uavsb3 {' '.join(words)}: no {command.module}"
    _needs(command)
    function = cli_main.load(command, "uavsb3")
    assert callable(function)
    script = ROOT / "scripts" / (command.script or "-")
    if script.is_file():
        spec = importlib.util.spec_from_file_location(f"_shim_{script.stem}", script)
        shim = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(shim)
        assert shim.main is function, f"{script.name} does not run {command.target}"


def test_shims_are_thin():
    """The scripts whose command lives in the package hold no logic of their own."""
    for _, command in SUBCOMMANDS:
        script = ROOT / "scripts" / (command.script or "-")
        if script.is_file() and command.module.split(".")[1] in ("cli", "experiments") \
                and _exists(command.module):
            text = script.read_text()
            if f"from {command.module} import main" in text:
                assert len(text.splitlines()) <= 15, f"{script.name}: more than a shim"


def test_help_lists_every_command_without_importing_them(capsys):
    assert cli_main.main(["--help"]) == 0
    out = capsys.readouterr().out
    assert out.startswith("usage: uavsb3 COMMAND")
    lines = out.splitlines()
    for words, command in SUBCOMMANDS:  # one line each, a group's as "GROUP SUB"
        found = [line for line in lines if line.split(None, len(words))[:len(words)] ==
                 list(words) and line.rstrip().endswith(command.help)]
        assert len(found) == 1, words
    assert max(len(line) for line in lines) <= 100
    # The listing itself imports no command module (that is what keeps it fast).
    done = _run([sys.executable, "-c", "import sys; from uavsb3.cli.main import main; "
                 "main(['--help']); print(sorted(m for m in sys.modules if m.startswith("
                 "('uavsb3.experiments', 'uavsb3.training', 'torch'))))"], ROOT)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip().splitlines()[-1] == "[]", done.stdout[-300:]


def test_a_group_lists_its_sub_choices(capsys):
    assert cli_main.main(["table", "--help"]) == 0
    out = capsys.readouterr().out
    assert out.startswith("usage: uavsb3 table COMMAND")
    for sub in ("baseline", "bound", "policy", "imitation", "rollout", "paired-vs-epg"):
        assert f"  {sub} " in out, sub
    assert cli_main.main(["bench"]) == 2
    assert "uavsb3 bench: error: a sub-command is required; choose from: env, train, rollout" \
        in capsys.readouterr().err


@pytest.mark.parametrize("argv,said", [
    (["tabel"], "unknown command 'tabel' (did you mean 'table'?); choose from: train, "),
    (["table", "bounds"], "uavsb3 table: error: unknown command 'bounds' (did you mean "
                          "'bound'?); choose from: baseline, bound,"),
    (["nothing-like-it"], "unknown command 'nothing-like-it'; choose from: train, evaluate"),
    ([], "a command is required; choose from: train, evaluate"),
    (["--frobnicate"], "unknown option '--frobnicate'; a command is required"),
])
def test_unknown_or_missing_command_is_a_clear_error(argv, said, capsys):
    assert cli_main.main(argv) == 2
    assert said in capsys.readouterr().err


def test_a_command_whose_module_is_absent_says_so(monkeypatch, capsys):
    monkeypatch.setitem(COMMANDS, "later", Command("uavsb3.cli.not_written_yet:main", "x.py",
                                                    "a command still being written"))
    with pytest.raises(SystemExit) as done:
        cli_main.main(["later", "--help"])
    assert done.value.code == 2
    assert "no module 'uavsb3.cli.not_written_yet'" in capsys.readouterr().err


def test_a_missing_optional_package_is_named(tmp_path, monkeypatch, capsys):
    (tmp_path / "uses_an_extra.py").write_text("import surely_not_installed_pkg\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    monkeypatch.setitem(COMMANDS, "extra", Command("uses_an_extra:main", None, "needs one"))
    with pytest.raises(SystemExit) as done:
        cli_main.main(["extra"])
    assert done.value.code == 2
    assert "needs the package 'surely_not_installed_pkg'" in capsys.readouterr().err


def test_the_subcommand_gets_the_rest_and_its_exit_code(monkeypatch):
    seen = {}

    def fake(argv):
        seen["argv"], seen["prog"] = argv, sys.argv[0]
        return 3

    monkeypatch.setattr(importlib.import_module("uavsb3.experiments.bound_table"), "main", fake)
    argv0 = sys.argv[0]
    assert cli_main.main(["table", "bound", "--seeds", "0", "1"]) == 3
    assert seen == {"argv": ["--seeds", "0", "1"], "prog": "uavsb3 table bound"}
    assert sys.argv[0] == argv0  # restored


# --- installed programs --------------------------------------------------------------------


def test_the_uavsb3_entry_point_is_the_registry_main():
    ep = _entry_point("uavsb3")
    assert ep.value == "uavsb3.cli.main:main"
    assert ep.load() is cli_main.main


@pytest.mark.parametrize("words,command", SUBCOMMANDS, ids=IDS)
def test_subcommand_help_is_its_own_parser(words, command, capsys, monkeypatch):
    """``uavsb3 SUB --help`` (in this process): the command's own argparse help, under its
    ``uavsb3 SUB`` name, exit 0."""
    _needs(command)
    monkeypatch.setenv("COLUMNS", "100")
    with pytest.raises(SystemExit) as done:
        cli_main.main([*words, "--help"])
    out = capsys.readouterr()
    assert done.value.code in (0, None), out.err[-2000:]
    assert out.out.startswith(_usage(words, command)), out.out[:300]


#: The subcommand started as a program in the default run (the executable's test starts
#: another); every one is under ``slow``: each program imports torch and scipy again, ~3 s of
#: CPU and ~10 s wall on a loaded 2-core machine, so all of them take minutes.
AS_PROGRAM = [("train",)]


@pytest.mark.parametrize("words", AS_PROGRAM, ids=[" ".join(w) for w in AS_PROGRAM])
def test_subcommand_help_as_a_program(words, tmp_path):
    """``python -m uavsb3 SUB --help`` started by the OS, from outside the checkout."""
    done = _run([sys.executable, "-m", "uavsb3", *words, "--help"], tmp_path)
    assert done.returncode == 0, done.stderr[-2000:]
    assert done.stdout.startswith(f"usage: uavsb3 {' '.join(words)} [-h]"), done.stdout[:300]


@pytest.mark.slow
@pytest.mark.parametrize("words,command", SUBCOMMANDS, ids=IDS)
def test_every_subcommand_help_as_a_program(words, command, tmp_path):
    """Every ``python -m uavsb3 SUB --help`` as a program (``make test-slow``)."""
    _needs(command)
    done = _run([sys.executable, "-m", "uavsb3", *words, "--help"], tmp_path)
    assert done.returncode == 0, done.stderr[-2000:]
    assert done.stdout.startswith(_usage(words, command)), done.stdout[:300]


def test_the_uavsb3_executable_answers(tmp_path):
    """The ``uavsb3`` wrapper pip wrote beside the interpreter: the listing, a subcommand's
    help, and an unknown command's error with the valid ones."""
    exe = _executable("uavsb3")
    done = _run([str(exe), "--help"], tmp_path)
    assert done.returncode == 0, done.stderr
    assert done.stdout.startswith("usage: uavsb3 COMMAND") and "  bench " in done.stdout
    done = _run([str(exe), "table", "policy", "--help"], tmp_path)
    assert done.returncode == 0, done.stderr
    assert done.stdout.startswith("usage: uavsb3 table policy [-h]"), done.stdout[:200]
    done = _run([str(exe), "trian"], tmp_path)
    assert done.returncode == 2
    assert "unknown command 'trian' (did you mean 'train'?)" in done.stderr


# --- the aliases -------------------------------------------------------------------------


@pytest.mark.parametrize("name", sorted(ALIASES))
def test_entry_point_resolves_to_the_package_main(name):
    module, _ = ALIASES[name]
    ep = _entry_point(name)
    assert ep.value == f"{module}:main"
    assert ep.load() is importlib.import_module(module).main


@pytest.mark.parametrize("name", sorted(ALIASES))
def test_alias_is_the_subcommand(name):
    module, _ = ALIASES[name]
    command = COMMANDS[name.removeprefix("uavsb3-")]
    assert isinstance(command, Command) and command.target == f"{module}:main"


@pytest.mark.parametrize("name", sorted(ALIASES))
def test_checkout_script_runs_the_same_main(name):
    module, script = ALIASES[name]
    spec = importlib.util.spec_from_file_location(f"_console_{script}", ROOT / "scripts" / script)
    wrapper = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(wrapper)
    assert wrapper.main is importlib.import_module(module).main


def _answer_help(exe: Path, monkeypatch, capsys) -> str:
    """Run the installed wrapper's code as ``<exe> --help`` in this process; its stdout."""
    monkeypatch.setattr(sys, "argv", [str(exe), "--help"])
    monkeypatch.setenv("COLUMNS", "100")
    with pytest.raises(SystemExit) as done:
        runpy.run_path(str(exe), run_name="__main__")
    out = capsys.readouterr()
    assert done.value.code in (0, None), out.err
    return out.out


@pytest.mark.parametrize("name", sorted(ALIASES))
def test_installed_alias_answers_help(name, monkeypatch, capsys):
    """The installed wrapper is an executable whose interpreter exists, and its code answers
    ``--help`` (run in this process; the subcommand tests above start programs)."""
    exe = _executable(name)
    if exe.suffix != ".exe":
        assert os.access(exe, os.X_OK), f"{exe} is not executable"
        shebang = exe.read_text().splitlines()[0]
        assert shebang.startswith("#!") and os.access(shebang[2:].split()[0], os.X_OK), shebang
    stdout = _answer_help(exe, monkeypatch, capsys)
    assert stdout.startswith(f"usage: {name} [-h]"), stdout[:200]
