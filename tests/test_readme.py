"""The Python examples of the README and of the pages it sends a first reader to run as
written (each ```python block on its own, from a folder where the repository's ``policies/``
is reachable, as from the repository root).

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
#: The files whose examples must run: the README and the guide and card pages it links.
PAGES = ("README.md", "docs/guide.md", "docs/cards.md")


def _blocks(page: str) -> list[str]:
    text = (ROOT / page).read_text(encoding="utf-8")
    return re.findall(r"^```python\n(.*?)^```", text, flags=re.M | re.S)


BLOCKS = [(page, block) for page in PAGES for block in _blocks(page)]
IDS = [f"{page}:{i}" for page in PAGES for i in range(len(_blocks(page)))]


def run_block(page: str, block: str, folder: Path, monkeypatch) -> None:
    (folder / "policies").symlink_to(ROOT / "policies", target_is_directory=True)
    monkeypatch.chdir(folder)
    exec(compile(block, page, "exec"), {"__name__": "__readme__"})


@pytest.mark.parametrize("page", PAGES)
def test_each_page_has_python_examples(page):
    assert _blocks(page), f"{page} has no ```python example"


def test_the_readme_quick_starts():
    blocks = _blocks("README.md")
    # The env through PettingZoo, stepped to the end with the agents' masks.
    assert any("parallel_env(" in b and "action_mask" in b for b in blocks)
    # The evaluation example is the natural line: a shipped policy loaded by path, evaluated
    # with no observation flag from the user (the card declares its channels).
    assert any("load_policy(\"policies/" in b and "evaluate(" in b and "obs_" not in b
               for b in blocks)
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    assert len(text.splitlines()) <= 150, "the README is a front page: 150 lines at most"
    for command in ("make install", "make test", "make test-slow", "uavsb3 evaluate",
                    "uavsb3 reproduce --figure"):
        assert command in text, f"the README lost {command!r}"


@pytest.mark.parametrize(("page", "block"), BLOCKS, ids=IDS)
def test_readme_block_runs_on_a_short_budget(page, block, tmp_path, monkeypatch):
    learn = RecurrentOffPolicyAlgorithm.learn

    def short_learn(self, total_timesteps, *args, **kwargs):
        cap = self.learning_starts + 1
        model = learn(self, min(total_timesteps, cap), *args, **kwargs)
        assert total_timesteps <= cap or self._n_updates > 0  # the cut run still trains
        return model

    monkeypatch.setattr(RecurrentOffPolicyAlgorithm, "learn", short_learn)
    run_block(page, block, tmp_path, monkeypatch)


@pytest.mark.slow
@pytest.mark.parametrize(("page", "block"), BLOCKS, ids=IDS)
def test_readme_block_runs_as_written(page, block, tmp_path, monkeypatch):
    run_block(page, block, tmp_path, monkeypatch)
