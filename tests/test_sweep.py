"""Parameter sweeps (gearfault.simulator.sweep) against ground truth.

* determinism: the same sweep gives identical tables and strobes sequentially, on loky with 2
  workers and on a dask LocalCluster (per-run seeds keyed by (depth, branch, value));
* a diverging value is recorded with its reason and the others complete;
* continuation forward vs backward over speed through the mesh resonance (constant stiffness,
  so the in-contact motion is linear): where the linear harmonic solution keeps the teeth in
  contact, the forward branch IS that solution (amplitude from (K − ω²M + iωC)⁻¹, to 1 %), and
  the backward branch sits on a second, larger attractor over a window below the resonance —
  the softening jump / hysteresis of a gear pair with backlash (Kahraman & Singh 1990);
* the waterfall's critical speed equals the linear model's natural frequency (f_m = f_n) within
  the speed grid resolution for a small excitation.
"""

from __future__ import annotations

import dataclasses
import math
import re

import numpy as np
import pandas as pd
import pytest
from pinned import pinned_operating

from gearfault.params import IntegrationOptions, Operating, Scenario, paper_pair
from gearfault.simulator.dynamics import build_model
from gearfault.simulator.mesh.stiffness import mesh_stiffness
from gearfault.simulator.mesh.table import StiffnessTable
from gearfault.simulator.sweep import (
    BifurcationResult,
    WaterfallResult,
    bifurcation_sweep,
    canonical_parameter,
    hysteresis,
    parameter_unit,
    resolve_parameter,
    waterfall,
)

op = pinned_operating


PAIR = paper_pair()
RPM = 2 * math.pi / 60
K_MEAN = 5.8946e8  # mean of the healthy potential-energy table [N/m]
CONST = StiffnessTable.constant(K_MEAN, 21)
SMALL = Scenario(
    operating=op(mesh_damping_ratio=0.05),
    integration=IntegrationOptions(transient_revolutions=20, record_revolutions=6),
)
BACKLASH = np.linspace(0.0, 5e-5, 5)


def _comparable(result: BifurcationResult) -> pd.DataFrame:
    return result.to_frame().drop(columns="seconds")


@pytest.fixture(scope="module")
def tables():
    return {0.0: mesh_stiffness(PAIR, None), 3e-3: mesh_stiffness(PAIR, _crack(3e-3))}


def _crack(depth):
    from gearfault.params import Crack

    return Crack(depth=depth)


@pytest.fixture(scope="module")
def sequential(tables) -> BifurcationResult:
    return bifurcation_sweep(
        "backlash",
        BACKLASH,
        crack_depths=(0.0, 3e-3),
        scenario=SMALL,
        stiffness_tables=tables,
        keep_states=True,
        backend="sequential",
        progress=False,
    )


def _assert_same(a: BifurcationResult, b: BifurcationResult) -> None:
    pd.testing.assert_frame_equal(_comparable(a), _comparable(b))
    for p, q in zip(a.points, b.points, strict=True):
        assert np.array_equal(p.mesh_y1, q.mesh_y1)
        assert np.array_equal(p.mesh_states, q.mesh_states)


def test_sequential_sweep_is_sane(sequential: BifurcationResult) -> None:
    f = sequential.to_frame()
    assert len(f) == 10 and set(f.status) == {"ok"}
    assert list(f.crack_depth) == [0.0] * 5 + [3e-3] * 5
    assert np.allclose(f.value[:5], BACKLASH)
    # 6 recorded revolutions of 21 mesh strobes each, with the full states kept
    pts = sequential.points
    assert all(p.mesh_y1.size == 126 and p.mesh_states.shape == (126, 10) for p in pts)
    assert all(np.array_equal(p.mesh_states[:, 0], p.mesh_y1) for p in sequential.points)
    # b = 0 has no clearance: the healthy run is period-1, the cracked one period-21
    assert f.detail[0] == "period-1" and f.detail[5] == "period-21"
    strobes = sequential.strobe_frame("mesh")
    assert len(strobes) == 10 * 126
    assert set(strobes.tooth) == set(range(21))


def test_loky_two_workers_gives_identical_results(sequential, tables) -> None:
    par = bifurcation_sweep(
        "backlash",
        BACKLASH,
        crack_depths=(0.0, 3e-3),
        scenario=SMALL,
        stiffness_tables=tables,
        keep_states=True,
        backend="loky",
        n_workers=2,
        progress=False,
    )
    _assert_same(sequential, par)


def test_dask_local_cluster_gives_identical_results(sequential, tables) -> None:
    distributed = pytest.importorskip("distributed")
    with (
        distributed.LocalCluster(
            n_workers=2, threads_per_worker=1, processes=False, dashboard_address=None
        ) as cluster,
        distributed.Client(cluster) as client,
    ):
        par = bifurcation_sweep(
            "backlash",
            BACKLASH,
            crack_depths=(0.0, 3e-3),
            scenario=SMALL,
            stiffness_tables=tables,
            keep_states=True,
            backend="dask",
            scheduler=client,
            progress=False,
        )
    _assert_same(sequential, par)


def test_seed_changes_only_the_evidence_not_the_strobes(sequential, tables) -> None:
    other = bifurcation_sweep(
        "backlash",
        BACKLASH,
        crack_depths=(0.0, 3e-3),
        scenario=SMALL,
        stiffness_tables=tables,
        keep_states=True,
        backend="sequential",
        progress=False,
        seed=99,
    )
    for p, q in zip(sequential.points, other.points, strict=True):
        assert np.array_equal(p.mesh_y1, q.mesh_y1)
    pairs = zip(sequential.points, other.points, strict=True)
    assert any(p.lyapunov != q.lyapunov for p, q in pairs)


def test_save_and_load_round_trip(sequential, tmp_path) -> None:
    path = sequential.save(tmp_path / "sweep.npz")
    back = BifurcationResult.load(path)
    pd.testing.assert_frame_equal(_comparable(back), _comparable(sequential))
    assert back.to_frame()["seconds"].isna().all()  # wall times are not saved: same bytes
    assert sequential.save(tmp_path / "again.npz").read_bytes() == path.read_bytes()
    for p, q in zip(sequential.points, back.points, strict=True):
        assert np.array_equal(p.mesh_y1, q.mesh_y1)
        assert np.array_equal(p.revolution_states, q.revolution_states)
    assert back.parameter == "backlash" and back.unit == "m"
    assert back.settings == sequential.settings
    with pytest.raises(ValueError, match="npz"):
        sequential.save(tmp_path / "sweep.parquet")


def test_diverging_value_is_recorded_and_the_others_complete() -> None:
    # 8 RK4 steps per mesh period: at 1000 r/min ω_max h ≈ 20 > 2.8 (RK4 unstable), at
    # 10 000 r/min ω_max h ≈ 2.0 (stable)
    sc = Scenario(
        operating=op(),
        integration=IntegrationOptions(
            steps_per_mesh_period=8, transient_revolutions=5, record_revolutions=6
        ),
    )
    res = bifurcation_sweep(
        "speed",
        [10000 * RPM, 1000 * RPM, 9000 * RPM],
        scenario=sc,
        stiffness_tables={0.0: CONST},
        backend="sequential",
        progress=False,
        lyapunov=True,
    )
    status = [p.status for p in res.points]
    assert status == ["ok", "failed", "ok"]
    bad = res.failures[0]
    assert bad.value == pytest.approx(1000 * RPM)
    assert "SimulationDiverged" in bad.failure and "1000 r/min" in bad.failure
    assert math.isnan(bad.lyapunov) and bad.mesh_y1.size == 0
    # continuation goes on past the failure from the last good state
    chained = bifurcation_sweep(
        "speed",
        [10000 * RPM, 1000 * RPM, 9000 * RPM],
        scenario=sc,
        stiffness_tables={0.0: CONST},
        backend="sequential",
        progress=False,
        continuation="forward",
    )
    assert [p.status for p in chained.points] == ["ok", "failed", "ok"]


def _linear_response(operating: Operating, rpm: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(|δ_dyn| / δ_static, |y₁| amplitude [m]) of the in-contact linear harmonic solution."""
    model = build_model(PAIR, operating, CONST)
    m, k_mat, c_mat = model.mass_matrix(), model.stiffness_matrix(), model.damping_matrix()
    p = model.projection()
    k = model.mean_normal_stiffness
    c = float(model.mesh_damping(k))
    er = operating.error_amplitude
    ratio, y1 = [], []
    for r in rpm:
        w = 21 * r * RPM
        q = np.linalg.solve(k_mat - w * w * m + 1j * w * c_mat, p * (k + 1j * w * c) * er)
        ratio.append(abs(p @ q - er) / (model.static_mesh_force / k))
        y1.append(abs(q[0]))
    return np.array(ratio), np.array(y1)


def test_continuation_exposes_the_softening_jump_and_hysteresis() -> None:
    oper = op(error_amplitude=5e-6)
    rpm = np.arange(9440.0, 9661.0, 20.0)
    sc = Scenario(
        operating=oper,
        integration=IntegrationOptions(transient_revolutions=60, record_revolutions=8),
    )
    res = bifurcation_sweep(
        "speed",
        rpm * RPM,
        scenario=sc,
        continuation="both",
        continuation_transient_revolutions=60,
        stiffness_tables={0.0: CONST},
        lyapunov=False,
        backend="loky",
        n_workers=2,
        progress=False,
    )
    ratio, lin_y1 = _linear_response(oper, rpm)
    fwd = np.array([p.amplitude for p in res.branch(0.0, "forward")])
    bwd = np.array([p.amplitude for p in res.branch(0.0, "backward")])
    in_contact = ratio < 0.99
    assert in_contact.sum() >= 6 and (~in_contact).sum() >= 2
    # the forward branch is the linear solution wherever that solution keeps contact
    np.testing.assert_allclose(fwd[in_contact], lin_y1[in_contact], rtol=0.01)
    # ... the backward branch too far below the resonance, but not in a window below it,
    # where a second (contact-losing, larger) attractor coexists with the linear one
    other = in_contact & (bwd > 1.2 * lin_y1)
    assert other.sum() >= 3
    assert np.all(np.abs(bwd[:2] - lin_y1[:2]) < 0.01 * lin_y1[:2])
    # beyond the loss of contact both branches are on the same (large) attractor
    assert abs(fwd[-1] - bwd[-1]) < 0.01 * fwd[-1]
    # hysteresis() reports the window (in rad/s), inside the speeds where contact holds
    windows = hysteresis(res, 0.0)
    assert windows
    lo, hi = windows[0]
    assert lo > rpm[0] * RPM and lo <= rpm[other][0] * RPM + 1e-9
    assert hi >= rpm[other][-1] * RPM - 1e-9


def test_waterfall_critical_speed_equals_natural_frequency() -> None:
    oper = op(error_amplitude=1e-6)  # small: the teeth never separate (linear)
    model = build_model(PAIR, oper, CONST)
    f_n = model.natural_frequencies()[2]  # the mode the mesh excites most in y1 (3461 Hz)
    step = 40.0
    rpm = np.arange(9400.0, 10401.0, step)
    sc = Scenario(
        operating=oper,
        integration=IntegrationOptions(transient_revolutions=20, record_revolutions=8),
    )
    res = waterfall(
        rpm * RPM,
        crack_depths=(0.0,),
        scenario=sc,
        stiffness_tables={0.0: CONST},
        backend="sequential",
        progress=False,
    )
    speed, amplitude = res.critical_speed(0)
    f_m = 21 * speed / (2 * math.pi)
    assert abs(f_m - f_n) <= 21 * step * RPM / (2 * math.pi)  # one grid step in f_m
    grid_speed, _ = res.critical_speed(0, refine=False)
    assert abs(grid_speed / RPM - f_n * 60 / 21) <= step
    # its amplitude is the linear harmonic solution's at that speed (1 %)
    _, lin = _linear_response(oper, np.array([speed / RPM]))
    assert amplitude == pytest.approx(lin[0], rel=0.02)
    # the spectrum peaks at the mesh frequency bin, and that line carries the response
    i = int(np.argmax(res.response_amplitude[0]))
    spec = res.amplitudes[0, i]
    freq = res.frequencies(i)
    assert freq[int(np.nanargmax(spec))] == pytest.approx(21 * res.speeds[i] / (2 * math.pi))
    assert res.mesh_amplitude[0, i] == pytest.approx(res.response_amplitude[0, i], rel=0.01)
    # a grid that stops below the resonance has no critical speed: its last point was reported
    below = dataclasses.replace(
        res,
        speeds=res.speeds[:5],
        amplitudes=res.amplitudes[:, :5],
        response_amplitude=res.response_amplitude[:, :5],
        mesh_amplitude=res.mesh_amplitude[:, :5],
        states=res.states[:, :5],
    )
    assert np.all(np.diff(below.response_amplitude[0]) > 0)  # 9400-9560 r/min: still rising
    with pytest.raises(
        ValueError,
        match=r"^no peak inside the speed grid: the largest amplitude is at its highest speed, "
        r"9560 r/min; widen the grid past it$",
    ):
        below.critical_speed(0)
    assert not below.to_frame()["is_peak"].any()
    assert res.to_frame()["is_peak"].sum() == 1
    assert res.natural_frequencies[2] == pytest.approx(f_n)


def test_waterfall_save_load_and_frame(tmp_path) -> None:
    sc = Scenario(
        operating=op(),
        integration=IntegrationOptions(transient_revolutions=5, record_revolutions=6),
    )
    res = waterfall(
        np.array([9000.0, 10000.0]) * RPM,
        crack_depths=(0.0, 3e-3),
        scenario=sc,
        stiffness_tables={0.0: CONST, 3e-3: CONST},
        backend="sequential",
        progress=False,
    )
    back = WaterfallResult.load(res.save(tmp_path / "w.npz"))
    np.testing.assert_array_equal(back.amplitudes, res.amplitudes)
    pd.testing.assert_frame_equal(back.to_frame(), res.to_frame())
    assert res.amplitudes.shape == (2, 2, 3 * 21 * 6 + 1)
    assert back.to_frame().is_peak.sum() == 0  # two speeds: every maximum is at an end


def test_parameter_names_and_units() -> None:
    assert resolve_parameter("backlash") == ("operating", "backlash")
    assert resolve_parameter("damping_ratio") == ("operating", "mesh_damping_ratio")
    assert resolve_parameter("depth") == ("crack", "depth")
    assert canonical_parameter("angle") == "crack_angle"
    assert parameter_unit("speed") == "rad/s" and parameter_unit("crack_depth") == "m"
    with pytest.raises(ValueError, match="not sweepable"):
        resolve_parameter("colour")


class _Ran(Exception):
    """Raised by the stand-in runner: the sweep got as far as running its tasks."""


def _record_work(monkeypatch: pytest.MonkeyPatch) -> list[str]:
    """Replace the sweep's stiffness tables and task runner by stand-ins that log each call."""
    from gearfault.simulator import sweep as sweep_module

    calls: list[str] = []

    def stiffness_for(*args: object, **kwargs: object) -> StiffnessTable:
        calls.append("stiffness")
        return CONST

    def execute(*args: object, **kwargs: object) -> None:
        calls.append("runs")
        raise _Ran

    monkeypatch.setattr(sweep_module, "stiffness_for", stiffness_for)
    monkeypatch.setattr(sweep_module, "_execute", execute)
    return calls


_BAD_EXECUTION: list[tuple[tuple[str, list[float]], dict[str, object], str]] = [
    (
        ("backlash", [1e-5]),
        {"backend": "threads"},
        "backend = 'threads' is not allowed; choose one of ('loky', 'dask', 'sequential')",
    ),
    (
        ("backlash", [1e-5]),
        {"backend": "loky", "n_workers": 0},
        "n_workers = 0 is out of range; allowed whole numbers >= 1",
    ),
    (
        ("backlash", [1e-5]),
        {"n_workers": 1.5},
        "n_workers = 1.5 is out of range; allowed whole numbers >= 1",
    ),
    (
        ("backlash", [1e-5]),
        {"scheduler": "tcp://x:1"},
        "scheduler = 'tcp://x:1' is only used with backend='dask', got backend='sequential'",
    ),
]
"""Execution settings refused by run_tasks, which the sweeps must refuse before any work."""


@pytest.mark.parametrize(
    ("args", "kwargs", "message"),
    [
        (
            ("backlash", [1e-5, -1e-5]),
            {},
            "Operating.backlash = -1e-05 m is out of range; allowed [0, 0.01] m",
        ),
        (
            ("backlash", [1e-5]),
            {"continuation": "sideways"},
            "continuation = 'sideways'; choose one of ('none', 'forward', 'backward', 'both')",
        ),
        (
            ("backlash", []),
            {},
            "values must be a non-empty list of finite numbers, got []",
        ),
        (
            ("backlash", [1e-5, math.nan]),
            {},
            "values must be a non-empty list of finite numbers, got [1e-05, nan]",
        ),
        (
            ("backlash", [1e-5]),
            {"crack_depths": (0.0, -1e-3)},
            "crack_depths must be >= 0 m, got (0.0, -0.001)",
        ),
        (
            ("backlash", [1e-5]),
            {"lyapunov": "sometimes"},
            "lyapunov = 'sometimes' is not allowed; choose True, False or 'auto'",
        ),
        (
            ("speed", [1000.0 * RPM, -1000.0 * RPM]),
            {},
            "Operating.speed = -104.72 rad/s is out of range; allowed (0, 100000] rad/s",
        ),
        *_BAD_EXECUTION,
    ],
)
def test_bad_values_fail_before_anything_runs(
    monkeypatch: pytest.MonkeyPatch,
    args: tuple[str, list[float]],
    kwargs: dict[str, object],
    message: str,
) -> None:
    calls = _record_work(monkeypatch)
    with pytest.raises(ValueError, match=f"^{re.escape(message)}$"):
        bifurcation_sweep(*args, **{"backend": "sequential", "progress": False, **kwargs})  # type: ignore[arg-type]
    assert calls == []  # no stiffness table was built and no run started


@pytest.mark.parametrize(("kwargs", "message"), [(k, m) for _, k, m in _BAD_EXECUTION])
def test_bad_execution_settings_fail_before_the_waterfall_builds_its_tables(
    monkeypatch: pytest.MonkeyPatch, kwargs: dict[str, object], message: str
) -> None:
    calls = _record_work(monkeypatch)
    with pytest.raises(ValueError, match=f"^{re.escape(message)}$"):
        waterfall([1000.0 * RPM], **{"backend": "sequential", "progress": False, **kwargs})  # type: ignore[arg-type]
    assert calls == []


def test_the_stand_ins_see_a_good_waterfall_build_its_tables_and_run() -> None:
    with pytest.MonkeyPatch.context() as monkeypatch:
        calls = _record_work(monkeypatch)
        with pytest.raises(_Ran):
            waterfall([1000.0 * RPM], backend="sequential", progress=False)
    assert calls == ["stiffness", "stiffness", "runs"]  # healthy and 4 mm, then the runs


def test_the_stand_ins_see_a_good_sweep_build_its_table_and_run() -> None:
    # the check above is only meaningful if a valid sweep reaches the stand-ins
    with pytest.MonkeyPatch.context() as monkeypatch:
        calls = _record_work(monkeypatch)
        with pytest.raises(_Ran):
            bifurcation_sweep("backlash", [1e-5], backend="sequential", progress=False)
    assert calls == ["stiffness", "runs"]


def test_crack_depth_sweep_builds_a_table_per_value() -> None:
    sc = Scenario(
        operating=op(mesh_damping_ratio=0.08),
        integration=IntegrationOptions(transient_revolutions=30, record_revolutions=6),
    )
    res = bifurcation_sweep(
        "crack_depth", [0.0, 3e-3], scenario=sc, backend="sequential", progress=False
    )
    details = [p.detail for p in res.points]
    # healthy period-1, cracked period-21 at the mesh strobe (ζ_m = 0.08 is regular)
    assert details == ["period-1", "period-21"]
    assert math.isnan(res.crack_depths[0])
