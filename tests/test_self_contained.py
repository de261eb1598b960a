"""The repository is self-contained: no tracked text file points at a path outside it.

A clone holds neither the project's design notes nor the paper's text, so a reference to
them (or to the machine the project was written on) is a dead link for every reader. The
model lives in ``docs/model.md``; code and docs point there instead. ``research/results`` holds
the probes' outputs exactly as the runs wrote them and is not checked; the probes, the index and
the log of ``research/`` are.
"""

from __future__ import annotations

from pathlib import Path

from helpers import text_or_none, tracked_files

ROOT = Path(__file__).resolve().parent.parent

# Built from pieces so that this file does not match itself.
FORBIDDEN = (
    "../" + "shared",
    "/" + "work/",
    "DESIGN" + ".md",
    "DESIGN" + " §",
    "seed" + "-paper",
)
SKIP_DIRS = ("research/results/",)
SKIP_SUFFIXES = (".zip", ".png", ".gif")


def outside_references(files: list[str], root: Path = ROOT) -> list[str]:
    """``file:line: ...`` for every line of ``files`` (relative to ``root``) that holds a
    forbidden string; skipped folders, binary and missing files are not read."""
    hits = []
    for name in files:
        if name.startswith(SKIP_DIRS) or name.lower().endswith(SKIP_SUFFIXES):
            continue
        text = text_or_none(root / name)
        if text is None:
            continue
        for lineno, line in enumerate(text.splitlines(), start=1):
            found = [s for s in FORBIDDEN if s in line]
            if found:
                hits.append(f"{name}:{lineno}: {', '.join(found)}: {line.strip()[:120]}")
    return hits


def test_no_reference_outside_the_repository():
    files = tracked_files(ROOT)
    assert files, "git ls-files listed nothing"
    hits = outside_references(files)
    if hits:
        print("\n".join(hits))
    assert not hits, (f"{len(hits)} line(s) refer to paths outside the repository "
                      "(point into docs/ instead):\n" + "\n".join(hits))


def test_the_check_finds_a_reference(tmp_path):
    """The grep itself works: a planted reference is reported with its file and line."""
    (tmp_path / "a.md").write_text("fine\nsee " + FORBIDDEN[2] + " §3\n", encoding="utf-8")
    (tmp_path / "b.zip").write_text(FORBIDDEN[0], encoding="utf-8")
    (tmp_path / "research" / "results").mkdir(parents=True)
    (tmp_path / "research" / "results" / "c.log").write_text(FORBIDDEN[4], encoding="utf-8")
    (tmp_path / "research" / "probes").mkdir(parents=True)
    (tmp_path / "research" / "probes" / "e.py").write_text(FORBIDDEN[0], encoding="utf-8")
    (tmp_path / "d.bin").write_bytes(b"\0" + FORBIDDEN[1].encode())
    hits = outside_references(["a.md", "b.zip", "research/results/c.log", "research/probes/e.py",
                               "d.bin", "gone.txt"], root=tmp_path)
    assert [h.split(":")[0] for h in hits] == ["a.md", "research/probes/e.py"]
    assert hits[0].startswith("a.md:2:")

