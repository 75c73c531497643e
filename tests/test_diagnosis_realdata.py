"""Real recordings (SpectraQuest, healthy vs broken tooth): leave-one-load-out.

The ground truth is the file: ``h30hzL`` recordings are healthy, ``b30hzL`` have a broken
tooth.  Skipped when the recordings are absent (they are never copied into the repository).
"""

from __future__ import annotations

import numpy as np
import pytest
from recordings import RECORDINGS as SPECTRAQUEST

from gearfault.diagnosis.estimators import DBSCANDiagnoser, HDBSCANDiagnoser
from gearfault.diagnosis.realdata import find_recordings, leave_one_load_out, recording_windows

DATA = SPECTRAQUEST
pytestmark = pytest.mark.skipif(not (DATA / "h30hz0.csv.gz").exists(), reason="recordings absent")


@pytest.fixture(scope="module")
def windows() -> dict[int, dict[str, object]]:
    return {
        load: {kind: recording_windows(path) for kind, path in pair.items()}
        for load, pair in find_recordings(DATA).items()
    }


def test_recordings_and_windows(windows: dict[int, dict[str, object]]) -> None:
    assert sorted(windows) == [0, 20, 40, 60, 80]
    for pair in windows.values():
        for frame in pair.values():
            assert 10 <= len(frame) <= 13  # 4-period windows of 88 000–115 000 samples
            assert np.all(frame["a1.sideband_level_factor"] > 0)


def test_leave_one_load_out_with_sidebands_and_level(windows):
    """Sideband level factor, sideband index and RMS of a1: ≥ 0.9 at every held-out load."""
    feats = ("a1.sideband_level_factor", "a1.sideband_index", "a1.raw_rms")
    res = leave_one_load_out(
        windows, lambda: DBSCANDiagnoser(reference="healthy", false_alarm_rate=0.05), feats
    )
    assert [r.load for r in res] == [0, 20, 40, 60, 80]
    assert min(r.balanced_accuracy for r in res) >= 0.9
    assert all(r.broken_section == "faulty" for r in res)


def test_sideband_level_alone_misses_broken_windows_at_60_percent(windows):
    """The sideband level factor alone: its healthy level rises with load, so the healthy
    windows of 80 % load reach the level of broken windows at 60 % — those fall inside the
    healthy density of the other loads (documented limit, docs/notes/diagnosis.md)."""
    res = leave_one_load_out(
        windows,
        lambda: HDBSCANDiagnoser(reference="healthy", false_alarm_rate=0.05),
        ("a1.sideband_level_factor",),
    )
    by_load = {r.load: r for r in res}
    assert all(r.healthy_recall >= 0.9 for r in res)
    assert by_load[0].broken_recall == 1.0 and by_load[40].broken_recall == 1.0
    assert by_load[60].broken_recall < 0.6
