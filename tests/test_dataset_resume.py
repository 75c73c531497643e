"""Resumable generation, tested by killing the generator for real (SIGKILL) and restarting it.

The generator runs as ``python -m gearfault dataset generate`` in its own process group; once
it has finished k chunks (and after a random extra delay, so the kill lands anywhere in the
compute / write cycle) the whole group gets SIGKILL.  Restarted, it must finish the set
without rewriting the finished chunks (their files keep their inode and mtime), and the result
must be byte-identical to an uninterrupted run.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from gearfault.simulator import dataset as D

RECIPE = """
name = "resume"
seed = 17
[design]
method = "grid"
chunk_runs = 2
[design.operating]
backlash = [0.0, 0.5e-5, 1.0e-5, 1.5e-5, 2.0e-5, 3.0e-5, 4.0e-5]
error_amplitude = 2.0e-5
[design.crack]
depth = 3.0e-3
[sensor]
snr_db = 40.0
samples_per_mesh_period = 16
[record]
spectrum_revolutions = 4
[mesh]
slices = 20
positions_per_mesh_period = 32
[integration]
steps_per_mesh_period = 64
transient_revolutions = 30
record_revolutions = 12
"""


def file_bytes(root: Path) -> dict[str, bytes]:
    return {
        str(p.relative_to(root)): p.read_bytes() for p in sorted(root.rglob("*")) if p.is_file()
    }


def finished_chunks(out: Path) -> list[Path]:
    return sorted((out / D.PROGRESS).glob("chunk-*.json")) if (out / D.PROGRESS).is_dir() else []


def start(recipe: Path, out: Path, workers: int) -> subprocess.Popen[bytes]:
    backend = "sequential" if workers == 1 else "loky"
    cmd = [sys.executable, "-m", "gearfault", "dataset", "generate", "--recipe", str(recipe),
           "--out", str(out), "--workers", str(workers), "--backend", backend,
           "--quiet"]  # fmt: skip
    return subprocess.Popen(
        cmd, start_new_session=True, stdout=subprocess.PIPE, stderr=subprocess.PIPE
    )


def kill_after(proc: subprocess.Popen[bytes], out: Path, chunks: int, delay: float) -> bool:
    """SIGKILL the generator's process group once ``chunks`` chunks are done (+ delay).

    Returns False when the generator finished before the kill.
    """
    deadline = time.monotonic() + 120
    while len(finished_chunks(out)) < chunks and proc.poll() is None:
        if time.monotonic() > deadline:
            break
        time.sleep(0.005)
    time.sleep(delay)
    if proc.poll() is not None:
        return False
    os.killpg(proc.pid, signal.SIGKILL)  # the generator and any worker it started
    proc.wait(timeout=30)
    assert proc.returncode == -signal.SIGKILL
    return True


def parts_identity(out: Path) -> dict[str, tuple[int, int]]:
    """(inode, mtime) of every finished chunk's parts."""
    ident = {}
    for record in finished_chunks(out):
        chunk = int(record.stem.split("-")[1])
        for kind in D.PARTS:
            st = (out / D.part_name(kind, chunk)).stat()
            ident[D.part_name(kind, chunk)] = (st.st_ino, st.st_mtime_ns)
    return ident


@pytest.fixture(scope="module")
def reference(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, dict[str, bytes]]:
    base = tmp_path_factory.mktemp("resume")
    recipe = base / "resume.toml"
    recipe.write_text(RECIPE)
    out = base / "uninterrupted"
    D.generate_dataset(recipe, out, backend="sequential", progress=False)
    return recipe, file_bytes(out)


def _kill_and_resume(
    reference: tuple[Path, dict[str, bytes]], tmp_path: Path, workers: int, kills: list[int]
) -> None:
    recipe, expected = reference
    out = tmp_path / "killed"
    rng = np.random.default_rng(len(kills) * 10 + workers)
    kept: dict[str, tuple[int, int]] = {}
    for k in kills:
        proc = start(recipe, out, workers)
        killed = kill_after(proc, out, k, float(rng.uniform(0.0, 0.15)))
        assert killed, "the generator finished before it could be killed"
        assert not (out / D.MANIFEST).exists()
        # every chunk with a record is intact: its parts match the record's checksums
        sha = D.load_recipe(recipe).sha256()
        for record in finished_chunks(out):
            chunk = int(record.stem.split("-")[1])
            assert D._chunk_done(out, chunk, sha) is not None
        now = parts_identity(out)
        for name, ident in kept.items():  # chunks finished before this restart were not redone
            assert now[name] == ident
        kept = now
        # (all chunks may be finished when the kill lands before the manifest, the set's own
        # commit point, as on session 20's faster machine; resuming then writes only that)
    final = start(recipe, out, workers)
    stdout, stderr = final.communicate(timeout=300)
    assert final.returncode == 0, stderr.decode()
    text = stdout.decode()
    assert f"{len(kept) // 3} finished chunks kept" in text
    assert file_bytes(out) == expected  # no run lost, duplicated or half-written
    after = {name: (out / name).stat() for name in kept}
    for name, (ino, mtime) in kept.items():
        assert (after[name].st_ino, after[name].st_mtime_ns) == (ino, mtime)
    ds = D.load_dataset(out)
    assert ds.runs["run_id"].tolist() == list(range(14))
    assert ds.points.groupby("run_id").size().nunique() == 1


def test_sigkill_then_resume_sequential(
    reference: tuple[Path, dict[str, bytes]], tmp_path: Path
) -> None:
    _kill_and_resume(reference, tmp_path, 1, [1, 4])


@pytest.mark.slow
def test_sigkill_then_resume_two_workers_many_times(
    reference: tuple[Path, dict[str, bytes]], tmp_path: Path
) -> None:
    _kill_and_resume(reference, tmp_path, 2, [1, 2, 4, 5])
