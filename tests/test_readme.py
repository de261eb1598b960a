"""The README's Python examples run as written (each ```python block on its own, from a
folder where the repository's ``policies/`` is reachable, as from the repository root).

The default suite runs each block with every ``learn`` of an A2CLSTM or DRQN cut to the
shortest budget that still trains (its ``learning_starts`` and one round of updates: the
20,000-step example is ~10 s of the suite otherwise); ``make test-slow`` runs the blocks
exactly as written, budgets included."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from uavsb3.algorithms.recurrent.base import RecurrentOffPolicyAlgorithm

ROOT = Path(__file__).resolve().parents[1]
BLOCKS = re.findall(r"^```python\n(.*?)^```", (ROOT / "README.md").read_text(encoding="utf-8"),
                    flags=re.M | re.S)
IDS = [f"block{i}" for i in range(len(BLOCKS))]


def run_block(block: str, folder: Path, monkeypatch) -> None:
    (folder / "policies").symlink_to(ROOT / "policies", target_is_directory=True)
    monkeypatch.chdir(folder)
    exec(compile(block, "README.md", "exec"), {"__name__": "__readme__"})


def test_the_readme_has_python_examples():
    assert BLOCKS
    # The evaluation example is the natural line: no observation flag from the user.
    assert any('evaluate(load_policy("policies/' in b and "obs_" not in b for b in BLOCKS)


@pytest.mark.parametrize("block", BLOCKS, ids=IDS)
def test_readme_block_runs_on_a_short_budget(block, tmp_path, monkeypatch):
    learn = RecurrentOffPolicyAlgorithm.learn

    def short_learn(self, total_timesteps, *args, **kwargs):
        cap = self.learning_starts + 1
        model = learn(self, min(total_timesteps, cap), *args, **kwargs)
        assert total_timesteps <= cap or self._n_updates > 0  # the cut run still trains
        return model

    monkeypatch.setattr(RecurrentOffPolicyAlgorithm, "learn", short_learn)
    run_block(block, tmp_path, monkeypatch)


@pytest.mark.slow
@pytest.mark.parametrize("block", BLOCKS, ids=IDS)
def test_readme_block_runs_as_written(block, tmp_path, monkeypatch):
    run_block(block, tmp_path, monkeypatch)
