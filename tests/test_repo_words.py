"""No tracker words in the repository: a reader of a clone has no tracker and no record of
who worked when, so a tracked text file names work by date and commit ("2026-11-20,
32aeef4"), never by a work period or a ticket number.

Every tracked text file (``git ls-files``; binaries skipped) is read, research logs included.
"""

from __future__ import annotations

import re
from pathlib import Path

from helpers import text_or_none, tracked_files

ROOT = Path(__file__).resolve().parent.parent

# Built from pieces so that this file does not match itself.
WORDS = re.compile("|".join((r"\b" + "sess" + r"ion\b",
                             "iss" + r"ue [0-9]+",
                             "iss" + r"ues? #[0-9]+")), re.IGNORECASE)
SKIP_SUFFIXES = (".zip", ".png", ".gif", ".pth", ".pt")


def tracker_words(files: list[str], root: Path = ROOT) -> list[str]:
    """``file:line: word: text`` for every line of ``files`` (relative to ``root``) with a
    tracker word; binary and missing files are not read."""
    hits = []
    for name in files:
        if name.lower().endswith(SKIP_SUFFIXES):
            continue
        text = text_or_none(root / name)
        if text is None:
            continue
        for lineno, line in enumerate(text.splitlines(), start=1):
            match = WORDS.search(line)
            if match:
                hits.append(f"{name}:{lineno}: {match.group(0)!r}: {line.strip()[:100]}")
    return hits


def test_no_tracker_words_in_tracked_files():
    files = tracked_files(ROOT)
    assert files, "git ls-files listed nothing"
    hits = tracker_words(files)
    assert not hits, (f"{len(hits)} line(s) name a work period or a ticket; name the work by "
                      "date and commit instead:\n" + "\n".join(hits))


def test_the_check_finds_each_word(tmp_path):
    """The patterns work: each planted word is found, with its file and line; look-alikes
    (a word that merely contains it, a number that is no ticket) are not."""
    planted = {
        "a.md": "fine\nthe fourteenth " + "Sess" + "ion ran\n",
        "b.py": "# see " + "iss" + "ue 20 item 1\n",
        "c.txt": "fixed in " + "iss" + "ues #7 and #8\n",
        "d.md": "two " + "sess" + "ions? no: " + "obsess" + "ion, issued 4 times\n",
    }
    for name, text in planted.items():
        (tmp_path / name).write_text(text, encoding="utf-8")
    (tmp_path / "e.zip").write_text("sess" + "ion", encoding="utf-8")
    (tmp_path / "f.bin").write_bytes(b"\0" + ("sess" + "ion").encode())
    hits = tracker_words([*planted, "e.zip", "f.bin", "gone.txt"], root=tmp_path)
    assert [h.split(":")[0] + ":" + h.split(":")[1] for h in hits] == ["a.md:2", "b.py:1",
                                                                      "c.txt:1"]
