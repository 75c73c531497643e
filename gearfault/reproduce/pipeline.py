"""``reproduce(out_dir)``: run the model for every figure of the paper and write the scorecard.

Stages (each timed):

1. Fig. 5 — stiffness tables of Tables 2 and 3 (C1–C3);
2. Figs. 6, 8, 12, 16 — bifurcation sweeps over speed, backlash, error amplitude and mesh
   damping for the crack depths (q = 0…4 mm), with the per-sweep held values of
   :mod:`gearfault.assumptions`; Figs. 9, 13, 17 — the q = 3 mm branch alone (C4, C6, C9, C10);
3. Fig. 7 — the waterfall over speed, healthy and q = 3 mm (C5);
4. Figs. 10–11, 14–15, 18–20 — four-panel responses at the paper's key values, healthy and
   q = 3 mm (C7, C8, and the sideband numbers of C9, C10);
5. the scorecard (Markdown + JSON) and a ``runs.json`` index of everything written.

``quick=True`` uses reduced grids (two crack depths, about a dozen values per sweep, shorter
runs) so that the whole pipeline runs in one to two minutes.
"""

from __future__ import annotations

import dataclasses
import json
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from gearfault import assumptions as A
from gearfault.fileio import atomic_write_text
from gearfault.params import (
    Crack,
    IntegrationOptions,
    MeshOptions,
    Operating,
    Scenario,
    check_int,
    check_range,
    paper_pair,
)
from gearfault.reproduce.calibration import DefaultSet
from gearfault.reproduce.explain import (
    contact_regime,
    explain_c4,
    explain_c5,
    explain_c6,
    explain_c9,
    explain_c10,
)
from gearfault.reproduce.scorecard import (
    CONTRAST_CAP_DB,
    SHARP_SIDEBANDS_DB,
    ClaimResult,
    Scorecard,
    claim_c4,
    claim_c5,
    claim_c7,
    claim_c8,
    line_levels,
    stiffness_claims,
    window_claim,
)

__all__ = [
    "KEY_RESPONSES",
    "ReproduceSettings",
    "defaults_from_assumptions",
    "reproduce",
]

DETAIL_DEPTH = 3.0e-3
"""Crack depth of the paper's detailed figures (Figs. 7, 9–11, 13–15, 17–20) [m]."""

KEY_RESPONSES: tuple[tuple[str, str, float], ...] = (
    ("fig10", "backlash", 1.0e-5),
    ("fig11", "backlash", 4.5e-5),
    ("fig14", "error_amplitude", 1.0e-5),
    ("fig15", "error_amplitude", 4.0e-5),
    ("fig18", "mesh_damping_ratio", 0.005),
    ("fig19", "mesh_damping_ratio", 0.03),
    ("fig20", "mesh_damping_ratio", 0.05),
)
"""(figure, swept parameter, key value [SI]) of the paper's four-panel response figures."""


def defaults_from_assumptions() -> DefaultSet:
    """The default set in :mod:`gearfault.assumptions`: global torque and bearing damping; the
    backlash (and speed) sweep holds the global er₁ and ζ_m, the error sweep and the damping
    sweep hold their ``SWEEP_*`` values."""
    return DefaultSet.build(
        A.INPUT_TORQUE.value,
        A.BEARING_DAMPING_RATIO.value,
        {
            "backlash": {
                "error_amplitude": A.ERROR_AMPLITUDE.value,
                "mesh_damping_ratio": A.MESH_DAMPING_RATIO.value,
            },
            "error_amplitude": {
                "backlash": A.SWEEP_ERROR_BACKLASH.value,
                "mesh_damping_ratio": A.SWEEP_ERROR_MESH_DAMPING_RATIO.value,
            },
            "mesh_damping_ratio": {
                "backlash": A.SWEEP_DAMPING_BACKLASH.value,
                "error_amplitude": A.SWEEP_DAMPING_ERROR_AMPLITUDE.value,
            },
        },
    )


def _grid(lo: float, hi: float, n: int) -> tuple[float, ...]:
    return tuple(float(v) for v in np.linspace(lo, hi, n))


@dataclass(frozen=True)
class ReproduceSettings:
    """Grids and run lengths of :func:`reproduce`.

    Attributes
    ----------
    quick : bool
        Reduced grids (tests, ``--quick``).
    crack_depths : tuple of float
        Crack depths of the bifurcation sweeps [m] (0 = healthy first).
    speed_values, backlash_values, error_values, damping_values : tuple of float
        Sweep values [rad/s, m, m, –].
    waterfall_speeds : tuple of float
        Speeds of the waterfall [rad/s].
    sweep_options : IntegrationOptions
        Run length of every sweep point.
    response_revolutions : int
        Recorded revolutions of the response figures (time series kept).
    response_samples_per_mesh_period : int
        Samples per mesh period kept in the response time series (divides the steps per
        mesh period).
    detail_depth : float
        Crack depth of the detailed figures [m].
    """

    quick: bool
    crack_depths: tuple[float, ...]
    speed_values: tuple[float, ...]
    backlash_values: tuple[float, ...]
    error_values: tuple[float, ...]
    damping_values: tuple[float, ...]
    waterfall_speeds: tuple[float, ...]
    sweep_options: IntegrationOptions
    response_revolutions: int = 12
    response_samples_per_mesh_period: int = 32
    detail_depth: float = DETAIL_DEPTH

    def __post_init__(self) -> None:
        owner = "ReproduceSettings"
        if not isinstance(self.sweep_options, IntegrationOptions):
            raise ValueError(
                f"{owner}.sweep_options must be an IntegrationOptions, got "
                f"{type(self.sweep_options).__name__}"
            )
        # each swept value through the object that holds it in a run, so the ranges are the
        # operating point's and the crack's own
        fields: dict[str, Callable[[float], object]] = {
            "crack_depths": lambda q: q == 0.0 or Scenario(crack=Crack(depth=q)),
            "speed_values": lambda v: dataclasses.replace(Operating(), speed=v),
            "backlash_values": lambda v: dataclasses.replace(Operating(), backlash=v),
            "error_values": lambda v: dataclasses.replace(Operating(), error_amplitude=v),
            "damping_values": lambda v: dataclasses.replace(Operating(), mesh_damping_ratio=v),
            "waterfall_speeds": lambda v: dataclasses.replace(Operating(), speed=v),
        }
        for name, check in fields.items():
            raw = getattr(self, name)
            if isinstance(raw, str) or not isinstance(raw, Sequence) or len(raw) == 0:
                raise ValueError(f"{owner}.{name} = {raw!r}: give a non-empty sequence of numbers")
            values = tuple(check_range(owner, name, v) for v in raw)
            for v in values:
                try:
                    check(v)
                except ValueError as exc:
                    raise ValueError(f"{owner}.{name}: {exc}") from None
            object.__setattr__(self, name, values)
        check_int(owner, "response_revolutions", self.response_revolutions, 1)
        n = self.sweep_options.steps_per_mesh_period
        per = check_int(
            owner, "response_samples_per_mesh_period", self.response_samples_per_mesh_period, 2
        )
        if n % per:
            raise ValueError(
                f"{owner}.response_samples_per_mesh_period = {per} must divide the steps per "
                f"mesh period ({n})"
            )
        detail = check_range(owner, "detail_depth", self.detail_depth, 0.0, lo_open=True)
        try:
            Scenario(crack=Crack(depth=detail))  # fits the paper's pinion
        except ValueError as exc:
            raise ValueError(f"{owner}.detail_depth: {exc}") from None

    @classmethod
    def full(cls) -> ReproduceSettings:
        """The full grids: q = 0…4 mm, about 75–100 values per sweep, 100 + 40 revolutions."""
        s_lo, s_hi = A.SWEEP_SPEED_RANGE.value
        b_lo, b_hi = A.SWEEP_BACKLASH_RANGE.value
        e_lo, e_hi = A.SWEEP_ERROR_AMPLITUDE_RANGE.value
        z_lo, z_hi = A.SWEEP_DAMPING_RANGE.value
        return cls(
            quick=False,
            crack_depths=(0.0, 1e-3, 2e-3, 3e-3, 4e-3),
            speed_values=_grid(s_lo, s_hi, 76),
            backlash_values=_grid(b_lo, b_hi, 101),
            error_values=_grid(e_lo, e_hi, 101),
            damping_values=_grid(z_lo, z_hi, 76),
            waterfall_speeds=_grid(s_lo, s_hi, 76),
            sweep_options=IntegrationOptions(transient_revolutions=100, record_revolutions=40),
        )

    @classmethod
    def reduced(cls) -> ReproduceSettings:
        """The quick grids: healthy and q = 3 mm, 11–16 values per sweep, 60 + 20 revolutions."""
        s_lo, s_hi = A.SWEEP_SPEED_RANGE.value
        b_lo, b_hi = A.SWEEP_BACKLASH_RANGE.value
        e_lo, e_hi = A.SWEEP_ERROR_AMPLITUDE_RANGE.value
        z_lo, z_hi = A.SWEEP_DAMPING_RANGE.value
        return cls(
            quick=True,
            crack_depths=(0.0, DETAIL_DEPTH),
            speed_values=_grid(s_lo, s_hi, 12),
            backlash_values=_grid(b_lo, b_hi, 16),
            error_values=_grid(e_lo, e_hi, 11),
            damping_values=_grid(z_lo, z_hi, 13),
            waterfall_speeds=_grid(s_lo, s_hi, 16),
            sweep_options=IntegrationOptions(transient_revolutions=60, record_revolutions=20),
            response_revolutions=6,
            response_samples_per_mesh_period=16,
        )

    def as_dict(self) -> dict[str, Any]:
        """Plain JSON-able form."""
        out = dataclasses.asdict(self)
        out["sweep_options"] = dataclasses.asdict(self.sweep_options)
        return out


def _global_default(name: str) -> float:
    """The global default of an operating-point field swept by the paper [SI]."""
    return {
        "backlash": A.BACKLASH.value,
        "error_amplitude": A.ERROR_AMPLITUDE.value,
        "mesh_damping_ratio": A.MESH_DAMPING_RATIO.value,
    }[name]


def _scenario(defaults: DefaultSet, sweep: str, options: IntegrationOptions) -> Scenario:
    """Base scenario of a sweep: its held values (the speed sweep holds the backlash sweep's
    values at the global backlash); the swept field is set point by point by the sweep."""
    held = "backlash" if sweep == "speed" else sweep
    operating = defaults.operating(held, _global_default(held))
    return Scenario(operating=operating, integration=options)


def _tables(depths: Sequence[float], mesh: MeshOptions) -> dict[float, Any]:
    from gearfault.simulator.mesh.stiffness import mesh_stiffness

    pair = paper_pair()
    return {
        float(d): mesh_stiffness(pair, None if d == 0.0 else Crack(depth=float(d)), mesh)
        for d in depths
    }


def _summary(analysis: Any) -> dict[str, Any]:
    return {
        "state": analysis.state,
        "mesh_period": analysis.mesh_period,
        "revolution_period": analysis.revolution_period,
        "lyapunov": float(analysis.lyapunov),
        "lyapunov_std": float(analysis.lyapunov_std),
        "k01": float(analysis.k01),
    }


def _key_runs(
    defaults: DefaultSet,
    tables: dict[float, Any],
    settings: ReproduceSettings,
) -> dict[str, dict[float, tuple[Any, dict[str, Any]]]]:
    """Responses (time series) and motion states at the key values, healthy and cracked."""
    from gearfault.simulator.analysis import analyse_run
    from gearfault.simulator.dynamics import simulate

    pair = paper_pair()
    opts = settings.sweep_options
    n = opts.steps_per_mesh_period
    if (
        settings.response_samples_per_mesh_period < 2
        or n % settings.response_samples_per_mesh_period
    ):
        raise ValueError(
            f"response_samples_per_mesh_period = {settings.response_samples_per_mesh_period} must "
            f"be >= 2 and divide the steps per mesh period ({n})"
        )
    resp_opts = dataclasses.replace(
        opts,
        record_revolutions=settings.response_revolutions,
        keep_every=n // settings.response_samples_per_mesh_period,
    )
    out: dict[str, dict[float, tuple[Any, dict[str, Any]]]] = {}
    for fig, sweep, value in KEY_RESPONSES:
        op = defaults.operating(sweep, value)
        out[fig] = {}
        for depth in (0.0, settings.detail_depth):
            crack = None if depth == 0.0 else Crack(depth=depth)
            table = tables[depth]
            state = _summary(analyse_run(pair, op, table, opts, crack=crack))
            resp = simulate(pair, op, table, resp_opts, crack=crack)
            out[fig][depth] = (resp, state)
    return out


def _natural_frequencies(table: Any, operating: Operating) -> list[float]:
    from gearfault.simulator.dynamics import build_model

    return [float(f) for f in build_model(paper_pair(), operating, table).natural_frequencies()]


def _c9_extra(
    result: ClaimResult, runs: dict[str, dict[float, tuple[Any, dict[str, Any]]]], depth: float
) -> ClaimResult:
    low = runs["fig14"]
    high = runs["fig15"]
    lc = line_levels(low[depth][0])
    lh = line_levels(low[0.0][0])
    numbers = dict(result.numbers)
    numbers["er_1e-5"] = {
        "healthy_state": low[0.0][1],
        "cracked_state": low[depth][1],
        "cracked_max_sideband_ratio": lc["max_sideband_ratio"],
        "healthy_max_sideband_ratio": lh["max_sideband_ratio"],
    }
    numbers["er_4e-5"] = {"healthy_state": high[0.0][1], "cracked_state": high[depth][1]}
    model = (
        result.model
        + f" At er₁ = 1e-5 m: healthy {low[0.0][1]['state']} (period {low[0.0][1]['mesh_period']}),"
        f" cracked {low[depth][1]['state']} (revolution period "
        f"{low[depth][1]['revolution_period']}), largest sideband {lc['max_sideband_ratio']:.3g}"
        f" of the carrier (healthy {lh['max_sideband_ratio']:.2g}); at er₁ = 4e-5 m: healthy "
        f"{high[0.0][1]['state']}, cracked {high[depth][1]['state']}."
    )
    return dataclasses.replace(result, model=model, numbers=numbers)


def _c10_extra(
    result: ClaimResult, runs: dict[str, dict[float, tuple[Any, dict[str, Any]]]], depth: float
) -> ClaimResult:
    """Add the sideband sharpness of the cracked responses at ζ_m = 0.005, 0.03, 0.05 to C10:
    sharp (≥ SHARP_SIDEBANDS_DB above the floor) at 0.05, masked (below it) at 0.005."""
    levels: dict[str, dict[str, Any]] = {}
    for fig, zeta in (("fig18", 0.005), ("fig19", 0.03), ("fig20", 0.05)):
        resp, state = runs[fig][depth]
        levels[f"{zeta:g}"] = {"state": state, **line_levels(resp)}
    sharp_05 = float(levels["0.05"]["sideband_to_floor_db"]) >= SHARP_SIDEBANDS_DB
    masked_005 = float(levels["0.005"]["sideband_to_floor_db"]) < SHARP_SIDEBANDS_DB
    numbers = dict(result.numbers)
    numbers["sidebands_cracked"] = levels
    numbers["sharp_sidebands_at_0.05"] = sharp_05
    numbers["sidebands_masked_at_0.005"] = masked_005
    model = (
        result.model
        + " Cracked sidebands around f_m above the spectral floor: "
        + ", ".join(
            f"ζ_m = {z}: {v['sideband_to_floor_db']:.0f} dB ({v['state']['state']})"
            for z, v in levels.items()
        )
        + f" (sharp ≥ {SHARP_SIDEBANDS_DB:g} dB; {CONTRAST_CAP_DB:g} dB = a clean periodic line)."
    )
    verdict = result.verdict
    if verdict == "reproduced" and not (sharp_05 and masked_005):
        verdict = "partly"
    return dataclasses.replace(result, model=model, numbers=numbers, verdict=verdict)


def _same_scenario(saved_json: str, scenario: Scenario) -> bool:
    from gearfault.config import scenario_to_dict

    return bool(json.loads(saved_json) == json.loads(json.dumps(scenario_to_dict(scenario))))


def _same_seed(saved: Mapping[str, Any], seed: int) -> bool:
    """Whether settings saved with a sweep or waterfall name the root seed ``seed``."""
    root = np.random.SeedSequence(seed)
    return bool(
        saved.get("seed_entropy") == root.entropy
        and list(saved.get("seed_spawn_key", [None])) == list(root.spawn_key)
    )


def _reusable_sweep(
    path: Path, values: Sequence[float], depths: Sequence[float], scenario: Scenario, seed: int
) -> Any:
    """The sweep saved at ``path`` if it has these values, depths, base scenario and seed, and
    was analysed as a sweep is now (Lyapunov exponent and 0-1 test on, the current
    averaging-extension length)."""
    from gearfault.simulator.sweep import BifurcationResult

    if not path.exists():
        return None
    try:
        old = BifurcationResult.load(path)
    except (OSError, ValueError, KeyError):
        return None
    saved = old.settings
    if (
        old.values.shape == (len(values),)
        and np.allclose(old.values, values, rtol=0, atol=0)
        and tuple(old.crack_depths) == tuple(depths)
        and _same_scenario(old.scenario_json, scenario)
        and _same_seed(saved, seed)
        and saved.get("lyapunov") is True
        and saved.get("zero_one") is True
        and saved.get("lyapunov_extension") == int(A.LYAPUNOV_EXTENSION.value)
    ):
        return old
    return None


def _reusable_waterfall(
    path: Path, speeds: Sequence[float], depths: Sequence[float], scenario: Scenario, seed: int
) -> Any:
    """The waterfall saved at ``path`` if it has these speeds, depths, base scenario and
    seed."""
    from gearfault.simulator.sweep import WaterfallResult

    if not path.exists():
        return None
    try:
        old = WaterfallResult.load(path)
    except (OSError, ValueError, KeyError):
        return None
    if (
        old.speeds.shape == (len(speeds),)
        and np.allclose(old.speeds, speeds, rtol=0, atol=0)
        and tuple(old.crack_depths) == tuple(depths)
        and _same_scenario(old.scenario_json, scenario)
        and _same_seed(old.settings, seed)
    ):
        return old
    return None


def _regimes(
    defaults: DefaultSet, table: Any, settings: ReproduceSettings, points: int = 11
) -> dict[str, list[dict[str, float]]]:
    """Contact regime of the healthy pair along the backlash, error and damping sweeps at
    ``points`` evenly spread values of each grid (for the explanations)."""
    out: dict[str, list[dict[str, float]]] = {}
    for sweep, values in (
        ("backlash", settings.backlash_values),
        ("error_amplitude", settings.error_values),
        ("mesh_damping_ratio", settings.damping_values),
    ):
        idx = np.unique(np.linspace(0, len(values) - 1, min(points, len(values))).round())
        chosen = [values[int(i)] for i in idx]
        ops = [defaults.operating(sweep, v) for v in chosen]
        out[sweep] = contact_regime(ops, chosen, table, settings.sweep_options)
    return out


def _explained(result: ClaimResult, text: str) -> ClaimResult:
    if result.verdict == "reproduced":
        return dataclasses.replace(result, explanation="")
    return dataclasses.replace(result, explanation=text)


def reproduce(
    out_dir: str | Path,
    *,
    quick: bool = False,
    settings: ReproduceSettings | None = None,
    defaults: DefaultSet | None = None,
    seed: int = 0,
    n_workers: int | None = None,
    backend: str = "loky",
    progress: bool = True,
    log: Callable[[str], None] | None = None,
    reuse: bool = False,
) -> Scorecard:
    """Regenerate the paper's Figs. 5–20 and write the scorecard into ``out_dir``.

    Parameters
    ----------
    out_dir : path-like
        Output directory (created): figures (PNG + SVG; Fig. 5 also PDF), sweep files
        (``.npz``), ``scorecard.md``, ``scorecard.json``, ``runs.json``.
    quick : bool
        Reduced grids (:meth:`ReproduceSettings.reduced`).
    settings : ReproduceSettings, optional
        Overrides ``quick``.
    defaults : DefaultSet, optional
        Default set (default :func:`defaults_from_assumptions`).
    seed : int
        Root seed of every sweep.
    n_workers, backend, progress
        Execution of the sweeps (:func:`gearfault.parallel.run_tasks`).
    log : callable, optional
        Receives one line per stage (e.g. ``print``).
    reuse : bool
        Load a sweep or waterfall file already in ``out_dir`` instead of recomputing it when
        its values, crack depths, base scenario and seed are the ones asked for and (sweeps)
        its runs were analysed with the current settings (to rebuild the figures and the
        scorecard after an interruption or a change of the evaluation).

    Returns
    -------
    Scorecard
    """
    from gearfault.plots.stiffness import (
        FIGURE5_ANGLE_CASES,
        FIGURE5_DEPTH_CASES,
        figure5,
        figure5_tables,
    )
    from gearfault.reproduce import figures as F
    from gearfault.simulator.sweep import bifurcation_sweep, waterfall

    say = log or (lambda _msg: None)
    settings = settings or (ReproduceSettings.reduced() if quick else ReproduceSettings.full())
    defaults = defaults or defaults_from_assumptions()
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    timings: dict[str, float] = {}
    files: dict[str, list[str]] = {}

    def rel(paths: Sequence[Path]) -> list[str]:
        return [str(Path(p).relative_to(out)) for p in paths]

    # 1. stiffness (Fig. 5, C1–C3)
    t0 = time.perf_counter()
    mesh = MeshOptions()
    fig5 = figure5_tables(paper_pair(), mesh)
    depth_tables = list(fig5["depth"].values())
    angle_tables = list(fig5["angle"].values())
    healthy = depth_tables[0]
    by_depth = {q: t for (q, _), t in zip(FIGURE5_DEPTH_CASES, depth_tables, strict=True) if q > 0}
    by_angle = {a: t for (q, a), t in zip(FIGURE5_ANGLE_CASES, angle_tables, strict=True) if q > 0}
    c1, c2, c3 = stiffness_claims(healthy, by_depth, by_angle)
    files["fig05"] = rel(figure5(out / "fig05_stiffness.png", tables=fig5))
    timings["stiffness"] = time.perf_counter() - t0
    say(f"Fig. 5 and C1–C3: {timings['stiffness']:.1f} s")

    # 2. bifurcation sweeps
    depths = tuple(sorted(set(settings.crack_depths) | {0.0, settings.detail_depth}))
    tables = _tables(depths, mesh)
    sweeps: dict[str, Any] = {}
    plan = (
        ("speed", settings.speed_values, "fig06", "fig06_speed_bifurcation", ()),
        (
            "backlash",
            settings.backlash_values,
            "fig08",
            "fig08_backlash_bifurcation",
            (1e-5, 4.5e-5),
        ),
        (
            "error_amplitude",
            settings.error_values,
            "fig12",
            "fig12_error_bifurcation",
            (1e-5, 4e-5),
        ),
        (
            "mesh_damping_ratio",
            settings.damping_values,
            "fig16",
            "fig16_damping_bifurcation",
            (0.005, 0.03, 0.05),
        ),
    )
    single = {"backlash": "fig09", "error_amplitude": "fig13", "mesh_damping_ratio": "fig17"}
    for sweep_name, values, fig, stem, marks in plan:
        t1 = time.perf_counter()
        scen = _scenario(defaults, sweep_name, settings.sweep_options)
        result = _reusable_sweep(out / f"{stem}.npz", values, depths, scen, seed) if reuse else None
        if result is None:
            result = bifurcation_sweep(
                sweep_name,
                values,
                crack_depths=depths,
                scenario=scen,
                stiffness_tables=tables,
                seed=seed,
                backend=backend,  # type: ignore[arg-type]
                n_workers=n_workers,
                progress=progress,
            )
        sweeps[sweep_name] = result
        result.save(out / f"{stem}.npz")
        files[fig] = rel(F.plot_bifurcation(result, out / f"{stem}.png", marks=marks))
        if sweep_name in single:
            key = single[sweep_name]
            files[key] = rel(
                F.plot_bifurcation_single(
                    result,
                    settings.detail_depth,
                    out / f"{key}_{sweep_name}_q{settings.detail_depth * 1e3:g}mm.png",
                    marks=marks,
                )
            )
        timings[f"sweep_{sweep_name}"] = time.perf_counter() - t1
        say(
            f"{sweep_name} sweep: {len(values)} values × {len(depths)} depths, "
            f"{timings[f'sweep_{sweep_name}']:.1f} s"
        )

    # 3. waterfall (Fig. 7, C5)
    t2 = time.perf_counter()
    wf_depths = (0.0, settings.detail_depth)
    wf_scen = _scenario(defaults, "speed", settings.sweep_options)
    wf = (
        _reusable_waterfall(
            out / "fig07_waterfall.npz", settings.waterfall_speeds, wf_depths, wf_scen, seed
        )
        if reuse
        else None
    )
    if wf is None:
        wf = waterfall(
            settings.waterfall_speeds,
            crack_depths=wf_depths,
            scenario=wf_scen,
            stiffness_tables={d: tables[d] for d in wf_depths},
            seed=seed,
            backend=backend,  # type: ignore[arg-type]
            n_workers=n_workers,
            progress=progress,
        )
    wf.save(out / "fig07_waterfall.npz")
    files["fig07"] = rel(F.plot_waterfall(wf, out / "fig07_waterfall.png"))
    op_speed = _scenario(defaults, "speed", settings.sweep_options).operating
    c5 = claim_c5(
        wf,
        _natural_frequencies(tables[0.0], op_speed),
        _natural_frequencies(tables[settings.detail_depth], op_speed),
    )
    timings["waterfall"] = time.perf_counter() - t2
    say(f"waterfall: {len(settings.waterfall_speeds)} speeds × 2, {timings['waterfall']:.1f} s")

    # 4. key responses
    t3 = time.perf_counter()
    runs = _key_runs(defaults, tables, settings)
    for fig, sweep_name, value in KEY_RESPONSES:
        pair_runs = runs[fig]
        name = {"backlash": "b", "error_amplitude": "er", "mesh_damping_ratio": "zeta"}[sweep_name]
        files[fig] = rel(
            F.plot_response_pair(
                [pair_runs[0.0][0], pair_runs[settings.detail_depth][0]],
                out / f"{fig}_{name}{value:g}.png",
            )
        )
    timings["responses"] = time.perf_counter() - t3
    say(f"key responses: {len(KEY_RESPONSES)} × 2 runs, {timings['responses']:.1f} s")

    # 5. scorecard
    dd = settings.detail_depth
    t4 = time.perf_counter()
    regimes = _regimes(defaults, tables[0.0], settings)
    timings["contact_regimes"] = time.perf_counter() - t4
    c4 = claim_c4(sweeps["speed"])
    c4 = _explained(c4, explain_c4(c4.numbers))
    c5 = _explained(c5, explain_c5(c5.numbers))
    c6 = window_claim(sweeps["backlash"], "C6")
    c6 = _explained(c6, explain_c6(c6.numbers, regimes["backlash"]))
    c6 = dataclasses.replace(c6, numbers={**c6.numbers, "contact_regime": regimes["backlash"]})
    c7 = claim_c7(
        runs["fig10"][dd][0], runs["fig10"][0.0][0], runs["fig10"][dd][1], runs["fig10"][0.0][1]
    )
    c8 = claim_c8(
        runs["fig11"][dd][0], runs["fig11"][0.0][0], runs["fig11"][dd][1], runs["fig11"][0.0][1]
    )
    c9 = _c9_extra(window_claim(sweeps["error_amplitude"], "C9"), runs, dd)
    c9 = _explained(c9, explain_c9(c9.numbers, regimes["error_amplitude"]))
    c9 = dataclasses.replace(
        c9, numbers={**c9.numbers, "contact_regime": regimes["error_amplitude"]}
    )
    c10 = _c10_extra(window_claim(sweeps["mesh_damping_ratio"], "C10"), runs, dd)
    c10 = _explained(c10, explain_c10(c10.numbers, regimes["mesh_damping_ratio"]))
    c10 = dataclasses.replace(
        c10, numbers={**c10.numbers, "contact_regime": regimes["mesh_damping_ratio"]}
    )
    figure_map = {
        "C1": ["fig05"],
        "C2": ["fig05"],
        "C3": ["fig05"],
        "C4": ["fig06"],
        "C5": ["fig07"],
        "C6": ["fig08", "fig09"],
        "C7": ["fig10"],
        "C8": ["fig11"],
        "C9": ["fig12", "fig13", "fig14", "fig15"],
        "C10": ["fig16", "fig17", "fig18", "fig19", "fig20"],
    }
    claims = []
    for c in (c1, c2, c3, c4, c5, c6, c7, c8, c9, c10):
        claims.append(c.with_files([f for key in figure_map[c.id] for f in files.get(key, [])]))
    timings["total"] = sum(timings.values())
    card = Scorecard(
        claims=tuple(claims),
        defaults=defaults.as_dict(),
        settings={**settings.as_dict(), "seed": seed, "backend": backend, "n_workers": n_workers},
        timings=timings,
    )
    written = card.write(out)
    index = {
        "figures": files,
        "scorecard": rel(written),
        "sweeps": [f"{p[3]}.npz" for p in plan] + ["fig07_waterfall.npz"],
        "agreement": {c.id: c.numbers.get("agreement") for c in claims if "agreement" in c.numbers},
    }
    atomic_write_text(out / "runs.json", json.dumps(index, indent=1, allow_nan=False))
    say(f"scorecard: {card.counts}")
    return card
