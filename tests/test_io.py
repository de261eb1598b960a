"""Atomic writes: a write that fails half-way leaves the last good file
intact and no temporary file behind; every writer of the project goes through uavsb3.core.io."""

from __future__ import annotations

import os
import re
import signal
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

from uavsb3 import ScenarioConfig
from uavsb3.core import UAVSim
from uavsb3.core import io as uio

ROOT = Path(__file__).resolve().parents[1]


class Boom(RuntimeError):
    pass


def names(folder: Path) -> list[str]:
    return sorted(p.name for p in folder.iterdir())


def test_text_and_bytes_replace_and_keep_mode(tmp_path):
    path = tmp_path / "sub" / "a.txt"
    uio.atomic_write_text(path, "one")
    uio.atomic_write_text(path, "two")
    assert path.read_text() == "two"
    assert names(path.parent) == ["a.txt"]
    mask = os.umask(0)
    os.umask(mask)
    assert path.stat().st_mode & 0o777 == 0o666 & ~mask  # not mkstemp's 0600
    uio.atomic_write_bytes(tmp_path / "b.bin", b"\x00\x01")
    assert (tmp_path / "b.bin").read_bytes() == b"\x00\x01"


@pytest.mark.parametrize("mode", ["w", "wb"])
def test_failure_half_way_keeps_the_last_good_file(tmp_path, mode):
    path = tmp_path / "f.dat"
    good = "good" if mode == "w" else b"good"
    half = "half-" * 1000 if mode == "w" else b"half-" * 1000
    with uio.atomic_write(path, mode) as fh:
        fh.write(good)
    with pytest.raises(Boom), uio.atomic_write(path, mode) as fh:
        fh.write(half)
        fh.flush()
        raise Boom("disk full")
    assert path.read_bytes() == b"good"
    assert names(tmp_path) == ["f.dat"]


def test_failure_on_a_new_file_leaves_nothing(tmp_path):
    with pytest.raises(Boom), uio.atomic_write(tmp_path / "new.txt") as fh:
        fh.write("x")
        raise Boom
    assert names(tmp_path) == []


def test_atomic_path_failure_and_missing_output(tmp_path):
    path = tmp_path / "pic.gif"
    path.write_bytes(b"old")
    with pytest.raises(Boom), uio.atomic_path(path) as tmp:
        assert tmp.parent == tmp_path and tmp.suffix == ".gif"
        tmp.write_bytes(b"partial")
        raise Boom
    with pytest.raises(FileNotFoundError, match="left no file"), uio.atomic_path(path) as tmp:
        tmp.unlink()
    assert path.read_bytes() == b"old"
    assert names(tmp_path) == ["pic.gif"]


def test_csv_writer_failing_mid_file(tmp_path, monkeypatch):
    path = tmp_path / "rows.csv"
    uio.atomic_write_csv(path, [{"a": 1, "b": 2}])
    good = path.read_text()

    class HalfWriter:
        def __init__(self, fh, fieldnames):
            self.fh = fh

        def writeheader(self):
            self.fh.write("a,b\n")

        def writerows(self, rows):
            self.fh.write("3,")
            raise Boom("killed mid-row")

    monkeypatch.setattr(uio.csv, "DictWriter", HalfWriter)
    with pytest.raises(Boom):
        uio.atomic_write_csv(path, [{"a": 3, "b": 4}])
    assert path.read_text() == good
    assert names(tmp_path) == ["rows.csv"]


def test_yaml_and_json_refuse_before_opening(tmp_path):
    path = tmp_path / "x.json"
    uio.atomic_write_json(path, {"a": 1})
    with pytest.raises(ValueError):
        uio.atomic_write_json(path, {"a": float("nan")})
    with pytest.raises(Exception, match="cannot represent"):
        uio.atomic_write_yaml(tmp_path / "x.yml", {"a": object()})
    assert names(tmp_path) == ["x.json"]
    assert path.read_text().strip() == '{\n  "a": 1\n}'


def test_savefig_real_and_failing(tmp_path):
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib.figure import Figure

    fig = Figure()
    fig.add_subplot().plot([0, 1], [1, 0])
    path = tmp_path / "fig.png"
    uio.atomic_savefig(fig, path)
    good = path.read_bytes()
    assert good[:8] == b"\x89PNG\r\n\x1a\n"

    def half(fh, **kwargs):
        fh.write(b"\x89PNG-partial")
        raise Boom

    fig.savefig = half
    with pytest.raises(Boom):
        uio.atomic_savefig(fig, path)
    assert path.read_bytes() == good
    assert names(tmp_path) == ["fig.png"]


def test_model_save_failing_mid_write(tmp_path):
    from uavsb3.training.run import atomic_save

    class Model:
        def __init__(self, fail: bool):
            self.fail = fail

        def save(self, fh):
            fh.write(b"PK" + b"x" * 4096)
            if self.fail:
                raise Boom("killed while zipping")

    assert atomic_save(Model(False), tmp_path / "m") == tmp_path / "m.zip"
    good = (tmp_path / "m.zip").read_bytes()
    with pytest.raises(Boom):
        uio.atomic_save_model(Model(True), tmp_path / "m.zip")
    assert (tmp_path / "m.zip").read_bytes() == good
    assert names(tmp_path) == ["m.zip"]


def test_gif_writer_failing_mid_write(tmp_path, monkeypatch):
    import imageio.v2 as imageio

    from uavsb3.envs.render import write_episode_gif

    config = ScenarioConfig(grid=(4, 4), n_uavs=2, horizon=3, n_stations=1)
    path = tmp_path / "ep.gif"
    sim = UAVSim(config, 1)
    sim.reset(seeds=[0])
    write_episode_gif(sim, lambda obs: np.zeros((1, 2), dtype=np.int64), path, slots=2)
    good = path.read_bytes()

    def half(target, frames, **kwargs):
        Path(target).write_bytes(b"GIF89a-partial")
        raise Boom

    monkeypatch.setattr(imageio, "mimsave", half)
    sim.reset(seeds=[0])
    with pytest.raises(Boom):
        write_episode_gif(sim, lambda obs: np.zeros((1, 2), dtype=np.int64), path, slots=2)
    assert path.read_bytes() == good
    assert names(tmp_path) == ["ep.gif"]


def test_evaluation_csv_and_config_yaml_are_atomic(tmp_path, monkeypatch):
    from uavsb3.evaluation import evaluate
    from uavsb3.schedulers import make_scheduler

    config = ScenarioConfig(grid=(4, 4), n_uavs=2, horizon=5, n_stations=1)
    result = evaluate(make_scheduler("serve"), config, [0])
    csv_path = result.to_csv(tmp_path / "e.csv")
    config.to_yaml(tmp_path / "c.yml")
    assert ScenarioConfig.from_yaml(tmp_path / "c.yml") == config
    good = csv_path.read_bytes(), (tmp_path / "c.yml").read_bytes()

    def fail_replace(src, dst):
        raise Boom("crash before the rename")

    monkeypatch.setattr(uio.os, "replace", fail_replace)
    with pytest.raises(Boom):
        result.to_csv(csv_path)
    with pytest.raises(Boom):
        config.replace(horizon=7).to_yaml(tmp_path / "c.yml")
    assert (csv_path.read_bytes(), (tmp_path / "c.yml").read_bytes()) == good
    assert names(tmp_path) == ["c.yml", "e.csv"]


def test_sigkill_mid_write_keeps_the_old_file(tmp_path):
    """A real process killed while writing: the destination keeps its old content (the
    temporary file it leaves is hidden, ``.<name>.*.tmp``)."""
    path = tmp_path / "big.bin"
    path.write_bytes(b"old")
    code = textwrap.dedent(f"""
        import sys, time
        from uavsb3.core.io import atomic_write
        with atomic_write({str(path)!r}, "wb") as fh:
            fh.write(b"new" * 1000)
            fh.flush()
            print("writing", flush=True)
            time.sleep(60)
    """)
    proc = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, cwd=ROOT)
    try:
        assert proc.stdout.readline().strip() == b"writing"
        proc.send_signal(signal.SIGKILL)
        proc.wait(timeout=30)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert path.read_bytes() == b"old"
    left = [n for n in names(tmp_path) if n != "big.bin"]
    assert len(left) == 1 and left[0].startswith(".big.bin.") and left[0].endswith(".tmp")


def test_bad_arguments_are_named(tmp_path):
    with pytest.raises(ValueError, match="mode"), uio.atomic_write(tmp_path / "a", "a"):
        pass
    with pytest.raises(IsADirectoryError, match="folder"):
        uio.atomic_write_text(tmp_path, "x")
    with pytest.raises(TypeError, match="text"):
        uio.atomic_write_text(tmp_path / "a", b"x")
    assert names(tmp_path) == []


# Direct writes that bypass uavsb3.core.io (the only place allowed to open files for writing).
# (Writers handed the temporary path of uavsb3.core.io.atomic_path, named ``tmp``, are fine.)
_DIRECT = re.compile(r"\.write_text\(|\.write_bytes\(|open\([^)]*[\"']w[b+]?[\"']|"
                     r"\.savefig\(|shutil\.copy\w*\((?![^)]*,\s*tmp\))|"
                     r"\.mimsave\((?!tmp)|\.imwrite\((?!tmp)")


def test_the_scan_flags_direct_writes():
    for line in ("p.write_text(x)", "open(p, 'w')", 'open(p, "wb")', "fig.savefig(p)",
                 "shutil.copyfile(a, b)", "imageio.mimsave(p, frames)"):
        assert _DIRECT.search(line), line
    for line in ("shutil.copyfile(src, tmp)", "imageio.mimsave(tmp, frames)",
                 "open(p) as fh", "p.read_text()"):
        assert not _DIRECT.search(line), line


def test_every_project_writer_goes_through_uavsb3_io():
    offenders = []
    files = [*sorted((ROOT / "uavsb3").rglob("*.py")), *sorted((ROOT / "scripts").glob("*.py"))]
    for path in files:
        if path.name == "io.py" and path.parent.name == "core":
            continue
        for no, line in enumerate(path.read_text().splitlines(), 1):
            if _DIRECT.search(line) and "atomic" not in line:
                offenders.append(f"{path.relative_to(ROOT)}:{no}: {line.strip()}")
    assert not offenders, ("write through uavsb3.core.io (atomic_write, atomic_path, "
                           "atomic_write_text/json/yaml/csv, atomic_savefig, atomic_save_model) "
                           "instead of:\n" + "\n".join(offenders))
