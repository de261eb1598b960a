"""The commands ``pip install`` puts on PATH (setup.cfg ``[options.entry_points]``): each is an
installed console script that resolves to its ``uavsb3.cli`` module's ``main`` and answers
``--help``; ``scripts/<name>.py`` runs the same function from a checkout."""

from __future__ import annotations

import importlib
import importlib.metadata
import importlib.util
import os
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


@pytest.fixture(scope="module")
def help_runs(tmp_path_factory):
    """``<command> --help`` of every installed command, started side by side (each one
    imports torch: ~3 s of CPU apiece), as ``name -> Popen``; each test waits for its own."""
    cwd = tmp_path_factory.mktemp("help")
    env = {**os.environ, "COLUMNS": "100"}
    procs = {}
    for name in sorted(COMMANDS):
        exe = Path(sys.executable).parent / name
        if exe.is_file():  # a missing one fails its own test, in _executable
            procs[name] = subprocess.Popen([str(exe), "--help"], stdout=subprocess.PIPE,
                                           stderr=subprocess.PIPE, text=True, cwd=cwd, env=env)
    yield procs
    for proc in procs.values():
        if proc.poll() is None:
            proc.kill()
            proc.communicate()


@pytest.mark.parametrize("name", sorted(COMMANDS))
def test_installed_command_answers_help(name, help_runs):
    _executable(name)
    stdout, stderr = help_runs[name].communicate(timeout=120)
    assert help_runs[name].returncode == 0, stderr
    assert stdout.startswith(f"usage: {name} [-h]"), stdout[:200]
