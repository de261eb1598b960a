"""The commands ``pip install`` puts on PATH (setup.cfg ``[options.entry_points]``): each is an
installed console script that resolves to its ``uavsb3.cli`` module's ``main`` and answers
``--help``; ``scripts/<name>.py`` runs the same function from a checkout."""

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

ROOT = Path(__file__).resolve().parents[1]

#: command -> (module of its main, the checkout script that wraps it)
COMMANDS = {
    "uavsb3-train": ("uavsb3.cli.train", "train.py"),
    "uavsb3-evaluate": ("uavsb3.cli.evaluate", "evaluate.py"),
    "uavsb3-reproduce": ("uavsb3.cli.reproduce", "reproduce.py"),
    "uavsb3-ship": ("uavsb3.cli.ship_policies", "ship_policies.py"),
}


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


@pytest.mark.parametrize("name", sorted(COMMANDS))
def test_entry_point_resolves_to_the_package_main(name):
    module, _ = COMMANDS[name]
    ep = _entry_point(name)
    assert ep.value == f"{module}:main"
    assert ep.load() is importlib.import_module(module).main


@pytest.mark.parametrize("name", sorted(COMMANDS))
def test_checkout_script_runs_the_same_main(name):
    module, script = COMMANDS[name]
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


@pytest.mark.parametrize("name", sorted(COMMANDS))
def test_installed_command_answers_help(name, monkeypatch, capsys):
    """The installed wrapper is an executable whose interpreter exists, and its code answers
    ``--help`` (run in this process: a subprocess per command imports torch and scipy again,
    ~3 s of CPU each; the next test runs one as a program)."""
    exe = _executable(name)
    if exe.suffix != ".exe":
        assert os.access(exe, os.X_OK), f"{exe} is not executable"
        shebang = exe.read_text().splitlines()[0]
        assert shebang.startswith("#!") and os.access(shebang[2:].split()[0], os.X_OK), shebang
    stdout = _answer_help(exe, monkeypatch, capsys)
    assert stdout.startswith(f"usage: {name} [-h]"), stdout[:200]


def test_an_installed_command_runs_as_a_program(tmp_path):
    """One command started by the OS as a shell starts it (pip writes the four wrappers from
    one template; the test above runs each one's code)."""
    name = "uavsb3-evaluate"
    env = {**os.environ, "COLUMNS": "100"}
    done = subprocess.run([str(_executable(name)), "--help"], capture_output=True, text=True,
                          cwd=tmp_path, env=env, timeout=120)
    assert done.returncode == 0, done.stderr
    assert done.stdout.startswith(f"usage: {name} [-h]"), done.stdout[:200]
