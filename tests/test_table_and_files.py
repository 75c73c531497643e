"""The stiffness-table contract and atomic file writing."""

from __future__ import annotations

import dataclasses
import math
import os
from pathlib import Path

import numpy as np
import pytest

from gearfault.fileio import atomic_path, atomic_write_text, sha256_file
from gearfault.simulator.mesh.table import StiffnessTable


def _ripple_table(n_per_mesh: int = 32, teeth: int = 21) -> StiffnessTable:
    n = teeth * n_per_mesh
    angle = np.arange(n) * 2 * math.pi / n
    k = 5e8 * (1 + 0.1 * np.cos(teeth * angle) + 0.02 * np.sin(angle))
    return StiffnessTable(angle=angle, stiffness=k, pinion_teeth=teeth, base_helix_angle=0.38)


def test_interpolation_is_periodic_and_exact_on_smooth_data():
    t = _ripple_table(64)
    x = np.linspace(-1.0, 8.0, 777)
    exact = 5e8 * (1 + 0.1 * np.cos(21 * x) + 0.02 * np.sin(x))
    # periodic cubic spline: error O(h^4), here < 1e-5 relative
    assert np.max(np.abs(t.at(x) - exact)) / 5e8 < 1e-5
    assert t.at(0.3) == pytest.approx(t.at(0.3 + 2 * math.pi), rel=1e-12)


def test_normal_direction_and_summary_values():
    t = _ripple_table()
    assert np.allclose(t.normal_stiffness(), t.stiffness / math.cos(0.38) ** 2)
    assert t.mean == pytest.approx(5e8, rel=1e-12)
    assert t.ripple == pytest.approx(0.24, rel=0.01)


@pytest.mark.parametrize(
    ("kwargs", "pattern"),
    [
        (
            {"stiffness": np.full(21 * 8, -1.0)},
            r"must be positive and finite; position 0 has -1\.0",
        ),
        ({"angle": np.linspace(0, 2 * math.pi, 21 * 8)}, "uniform periodic grid"),
        ({"pinion_teeth": 2.5}, "pinion_teeth must be a whole number"),
        ({"base_helix_angle": 2.0}, r"base_helix_angle = 2 rad; allowed \[0, π/2\)"),
    ],
)
def test_table_validation(kwargs, pattern):
    n = 21 * 8
    base = {
        "angle": np.arange(n) * 2 * math.pi / n,
        "stiffness": np.full(n, 4e8),
        "pinion_teeth": 21,
    }
    base.update(kwargs)
    with pytest.raises(ValueError, match=pattern):
        StiffnessTable(**base)


def test_table_is_read_only():
    t = StiffnessTable.constant(4e8, 21)
    with pytest.raises(ValueError):
        t.stiffness[0] = 1.0


def test_table_components_cannot_be_changed_after_validation():
    """The components were a plain dict in the frozen table: an entry of any shape (here 3
    values on a 64-point grid) could be added or swapped in after the shape check, and
    ``to_csv`` then failed (too short) or wrote a part of it (too long); left alone in session
    11, fixed in session 12."""
    import pickle

    angle = np.arange(64) * 2 * math.pi / 64
    t = StiffnessTable(angle, np.full(64, 4e8), 21, components={"pairs": np.full(64, 1.5)})
    with pytest.raises(TypeError):
        t.components["pairs"] = np.zeros(3)  # type: ignore[index]
    with pytest.raises(TypeError):
        del t.components["pairs"]  # type: ignore[attr-defined]
    with pytest.raises(AttributeError, match="read-only"):
        t.components.update = None  # type: ignore[method-assign]
    with pytest.raises(ValueError, match="read-only"):
        t.components["pairs"][0] = 2.0
    assert list(t.components) == ["pairs"] and dict(t.components)["pairs"][5] == 1.5
    back = pickle.loads(pickle.dumps(t))  # worker processes receive tables
    assert list(back.components) == ["pairs"]
    assert np.array_equal(back.components["pairs"], t.components["pairs"])
    with pytest.raises(ValueError, match=r"components\['bad'\] has shape \(3,\)"):
        dataclasses.replace(t, components={**t.components, "bad": np.zeros(3)})


def test_csv_round_trip_and_user_file(tmp_path):
    t = _ripple_table()
    t = StiffnessTable(t.angle, t.stiffness, 21, 0.38, components={"pairs": np.full(t.size, 3.5)})
    p = tmp_path / "k.csv"
    t.to_csv(p)
    back = StiffnessTable.from_csv(p)
    assert np.array_equal(back.stiffness, t.stiffness) and back.base_helix_angle == 0.38
    assert np.array_equal(back.components["pairs"], t.components["pairs"])
    # a component's column carries its unit; the name comes back without it
    comps = {"hertz": np.full(t.size, 1e9), "pairs_in_contact": np.full(t.size, 1.5)}
    dataclasses.replace(t, components=comps).to_csv(p)
    header = next(line for line in p.read_text().splitlines() if not line.startswith("#"))
    assert header == "angle_rad,stiffness_N_per_m,hertz_N_per_m,pairs_in_contact"
    assert set(StiffnessTable.from_csv(p).components) == {"hertz", "pairs_in_contact"}
    user = tmp_path / "user.csv"
    user.write_text(
        "angle_rad,stiffness_N_per_m\n"
        + "".join(f"{float(a)!r},{float(k)!r}\n" for a, k in zip(t.angle, t.stiffness, strict=True))
    )
    with pytest.raises(ValueError, match="pinion_teeth is not in the file"):
        StiffnessTable.from_csv(user)
    assert StiffnessTable.from_csv(user, pinion_teeth=21).mean == pytest.approx(t.mean)
    bad = tmp_path / "bad.csv"
    bad.write_text("a,b\n1,2\n")
    with pytest.raises(ValueError, match="header 'angle_rad,stiffness_N_per_m'"):
        StiffnessTable.from_csv(bad)


def test_atomic_write_leaves_old_file_on_failure(tmp_path):
    dest = tmp_path / "out.txt"
    atomic_write_text(dest, "old")
    with pytest.raises(RuntimeError), atomic_path(dest) as tmp:
        tmp.write_text("half")
        raise RuntimeError("crash mid-write")
    assert dest.read_text() == "old"
    assert sorted(os.listdir(tmp_path)) == ["out.txt"]  # no temporary left behind
    atomic_write_text(dest, "new")
    assert dest.read_text() == "new"
    mask = os.umask(0)
    os.umask(mask)
    assert dest.stat().st_mode & 0o777 == 0o666 & ~mask  # not mkstemp's 0600
    assert sha256_file(dest) == "11507a0e2f5e69d5dfa40a62a1bd7b6ee57e6bcd85c67c9b8431b36fff21c437"


@pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="named pipes are POSIX")
def test_a_device_or_pipe_destination_is_written_into_not_replaced(tmp_path):
    """``--out /dev/null`` renamed the temporary file over the device (as root, /dev/null
    became a regular file for the whole machine). A named pipe stands in for the device."""
    import stat

    from gearfault.cli.common import checked_output_file

    pipe = tmp_path / "pipe.csv"
    os.mkfifo(pipe)
    reader = os.open(pipe, os.O_RDONLY | os.O_NONBLOCK)  # a reader, so a writer can open
    try:
        assert checked_output_file(str(pipe), "--out") == pipe
        atomic_write_text(pipe, "a,b\n1,2\n")
        assert stat.S_ISFIFO(os.stat(pipe).st_mode)
        assert os.read(reader, 100) == b"a,b\n1,2\n"
    finally:
        os.close(reader)
    assert os.listdir(tmp_path) == ["pipe.csv"]  # the temporary went to the system's temp dir


def test_files_written_together_are_never_mixed_with_an_earlier_set(tmp_path, monkeypatch):
    """A crash between the renames of a pair leaves new files only, never one new, one old."""
    from gearfault.fileio import atomic_paths

    a, b = tmp_path / "x.npz", tmp_path / "x.csv"
    a.write_text("old a")
    b.write_text("old b")
    real_replace = os.replace
    calls = []

    def crash_on_second(src, dst):
        calls.append(dst)
        if len(calls) == 2:
            raise KeyboardInterrupt  # the process is stopped between the two renames
        real_replace(src, dst)

    monkeypatch.setattr(os, "replace", crash_on_second)
    with pytest.raises(KeyboardInterrupt), atomic_paths(a, b) as (ta, tb):
        ta.write_text("new a")
        tb.write_text("new b")
    present = {p.name: p.read_text() for p in tmp_path.iterdir()}
    assert all(text.startswith("new") for text in present.values()), present
    assert len(present) == 1  # one renamed, the other's temporary removed
    monkeypatch.setattr(os, "replace", real_replace)
    with atomic_paths(a, b) as (ta, tb):
        ta.write_text("newer a")
        tb.write_text("newer b")
    assert (a.read_text(), b.read_text()) == ("newer a", "newer b")
    with pytest.raises(ValueError), atomic_paths(a, b) as (ta, tb):
        ta.write_text("never")
        raise ValueError("the writer failed")
    assert (a.read_text(), b.read_text()) == ("newer a", "newer b")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["x.csv", "x.npz"]


@pytest.mark.skipif(not Path("/dev/full").exists(), reason="needs /dev/full")
def test_a_pair_whose_second_write_fails_on_the_device_keeps_the_first_old_file(tmp_path):
    """The old files were removed before the writes were flushed: with ``runs.csv`` a link to
    /dev/full the copy failed (ENOSPC) after the old ``sweep.npz`` was gone — neither old
    nor new was left (a helper's review)."""
    from gearfault.fileio import atomic_paths

    npz, csv = tmp_path / "sweep.npz", tmp_path / "runs.csv"
    npz.write_text("OLD npz")
    csv.symlink_to("/dev/full")
    with pytest.raises(OSError, match="No space left"), atomic_paths(npz, csv) as (a, b):
        a.write_text("NEW npz")
        b.write_text("NEW csv")
    assert npz.read_text() == "OLD npz"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["runs.csv", "sweep.npz"]


@pytest.mark.skipif(not Path("/dev/full").exists(), reason="no /dev/full")
def test_a_full_device_names_the_output_it_could_not_write():
    """A write error with no file name ("[Errno 28] No space left on device") names the
    destination, so the command line's one-line error says where."""
    with pytest.raises(OSError, match=r"No space left on device: '/dev/full'") as info:
        atomic_write_text("/dev/full", "x" * 100)
    assert info.value.filename == "/dev/full"
