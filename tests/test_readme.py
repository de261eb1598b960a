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


def _slug(heading: str) -> str:
    """GitHub's anchor of a Markdown heading."""
    return re.sub(r"[^\w\- ]", "", heading.strip().lower()).replace(" ", "-")


def _anchors(path: Path) -> set[str]:
    text = path.read_text(encoding="utf-8")
    return (set(re.findall(r'<a id="([^"]+)"', text))
            | {_slug(h) for h in re.findall(r"^#+ (.*)$", text, flags=re.M)})


def broken_links(files: list[Path]) -> list[str]:
    """``file: link`` for every relative Markdown link of ``files`` (outside code blocks) whose
    file does not exist or whose ``#anchor`` is neither a heading nor an ``<a id>`` there."""
    bad = []
    for page in files:
        text = re.sub(r"```.*?```", "", page.read_text(encoding="utf-8"), flags=re.S)
        for url in re.findall(r"\]\(([^)\s]+)\)", text):
            if url.startswith(("http://", "https://", "mailto:")):
                continue
            path, _, anchor = url.partition("#")
            target = (page.parent / path).resolve() if path else page
            if not target.exists():
                bad.append(f"{page.name}: {url} (no such file)")
            elif anchor and target.suffix == ".md" and anchor not in _anchors(target):
                bad.append(f"{page.name}: {url} (no such anchor)")
    return bad


def test_the_readme_and_docs_links_resolve():
    pages = [ROOT / "README.md", ROOT / "CHANGELOG.md", *sorted((ROOT / "docs").glob("*.md"))]
    bad = broken_links(pages)
    assert not bad, "broken links:\n" + "\n".join(bad)


def test_the_link_check_finds_a_broken_link(tmp_path):
    (tmp_path / "b.md").write_text("## A heading, with words\n", encoding="utf-8")
    (tmp_path / "a.md").write_text(
        "[ok](b.md#a-heading-with-words) [gone](c.md) [anchor](b.md#nope) [web](https://x.y)\n"
        "```\n[in code](d.md)\n```\n", encoding="utf-8")
    assert broken_links([tmp_path / "a.md"]) == ["a.md: c.md (no such file)",
                                                 "a.md: b.md#nope (no such anchor)"]
