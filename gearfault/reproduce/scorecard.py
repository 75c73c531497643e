"""The paper's scorecard: every claim C1–C10 against the model, in numbers, with a verdict.

The functions here are pure: they take computed model results (stiffness tables, bifurcation
sweeps, a waterfall, responses) and return a :class:`ClaimResult` each — what the paper says,
what the model gives (numbers), ``"reproduced"`` / ``"partly"`` / ``"not reproduced"``, and for
a claim that does not fully hold an explanation in physical terms.  :class:`Scorecard` writes
the Markdown and JSON files (atomically).  The runs themselves are made by
:mod:`gearfault.reproduce.pipeline`.

Verdict rules (stated here so that they can be checked):

* window claims (C6, C9, C10): the *agreement* is the mean, over the stated windows and the
  crack depths, of the fraction of sweep points whose motion state is the stated one
  (:func:`gearfault.reproduce.calibration.state_matches`); ≥ 0.8 reproduced, ≥ 0.5 partly,
  else not reproduced;
* the other claims list their sub-claims; all true → reproduced, at least half → partly, else
  not reproduced.
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from gearfault.fileio import atomic_write_text
from gearfault.reproduce.calibration import state_matches
from gearfault.reproduce.claims import CLAIMS, Claim

__all__ = [
    "CONTRAST_CAP_DB",
    "MARKED_AMPLITUDE_RATIO",
    "PARTLY_AT",
    "REPRODUCED_AT",
    "SHARP_SIDEBANDS_DB",
    "VERDICTS",
    "ClaimResult",
    "Scorecard",
    "claim_c4",
    "claim_c5",
    "claim_c7",
    "claim_c8",
    "line_levels",
    "model_intervals",
    "point_summary",
    "stiffness_claims",
    "verdict_from_agreement",
    "verdict_from_checks",
    "window_agreement",
    "window_claim",
]

FloatArray = NDArray[np.float64]

VERDICTS: tuple[str, ...] = ("reproduced", "partly", "not reproduced")
REPRODUCED_AT = 0.8
"""Window agreement from which a window claim counts as reproduced."""
PARTLY_AT = 0.5
"""Window agreement from which a window claim counts as partly reproduced."""
CONTRAST_CAP_DB = 120.0
"""Sideband-to-floor ratios are capped here [dB]: beyond, the floor of a periodic run is
round-off and the number means "a clean line", nothing more."""
SHARP_SIDEBANDS_DB = 40.0
"""Sidebands at least this far above the spectral floor around f_m count as sharp [dB]."""
MARKED_AMPLITUDE_RATIO = 1.01
"""C5: the crack must raise the amplitude at the critical speed by more than 1 % to count
(the paper: "markedly higher"); a smaller change is within the speed grid's resolution."""


@dataclass(frozen=True)
class ClaimResult:
    """One claim against the model.

    Attributes
    ----------
    id, figures, title : str
        From :data:`~gearfault.reproduce.claims.CLAIMS`.
    paper : str
        What the paper says.
    model : str
        What the model gives, in words and numbers.
    numbers : dict
        The measured numbers (SI units; keys say the unit where it is not SI-obvious).
    verdict : str
        One of :data:`VERDICTS`.
    explanation : str
        Why a claim does not (fully) hold, in physical terms ("" when reproduced).
    files : tuple of str
        Figure files of this claim (relative to the output directory).
    """

    id: str
    figures: str
    title: str
    paper: str
    model: str
    numbers: dict[str, Any]
    verdict: str
    explanation: str = ""
    files: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        if self.verdict not in VERDICTS:
            raise ValueError(f"verdict = {self.verdict!r} is not one of {VERDICTS}")

    def with_files(self, files: Sequence[str]) -> ClaimResult:
        """A copy listing ``files``."""
        return ClaimResult(
            self.id,
            self.figures,
            self.title,
            self.paper,
            self.model,
            self.numbers,
            self.verdict,
            self.explanation,
            tuple(files),
        )

    def as_dict(self) -> dict[str, Any]:
        """Plain JSON-able form."""
        return {
            "id": self.id,
            "figures": self.figures,
            "title": self.title,
            "paper": self.paper,
            "model": self.model,
            "numbers": _plain(self.numbers),
            "verdict": self.verdict,
            "explanation": self.explanation,
            "files": list(self.files),
        }


def _plain(obj: Any) -> Any:
    if isinstance(obj, Mapping):
        return {str(k): _plain(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [_plain(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return [_plain(v) for v in obj.tolist()]
    if isinstance(obj, np.integer):
        return int(obj)
    if isinstance(obj, np.floating | float):
        v = float(obj)
        return v if math.isfinite(v) else None
    if isinstance(obj, np.bool_):
        return bool(obj)
    return obj


def _summarise(value: Any) -> Any:
    """Long grids as "n values from a to b" (for the Markdown; the JSON keeps them all)."""
    if (
        isinstance(value, list | tuple)
        and len(value) > 6
        and all(isinstance(v, int | float) for v in value)
    ):
        return f"{len(value)} values from {min(value):.6g} to {max(value):.6g}"
    return _plain(value)


def _result(c: Claim, model: str, numbers: dict[str, Any], verdict: str, why: str) -> ClaimResult:
    return ClaimResult(
        c.id,
        c.figures,
        c.title,
        c.statement,
        model,
        numbers,
        verdict,
        "" if verdict == "reproduced" else why,
    )


def verdict_from_agreement(agreement: float) -> str:
    """Verdict of a window claim from its agreement in [0, 1] (module docstring)."""
    if not math.isfinite(agreement):
        return "not reproduced"
    if agreement >= REPRODUCED_AT:
        return "reproduced"
    if agreement >= PARTLY_AT:
        return "partly"
    return "not reproduced"


def verdict_from_checks(checks: Mapping[str, bool]) -> str:
    """Verdict from sub-claims: all true → reproduced, ≥ half → partly, else not reproduced."""
    if not checks:
        raise ValueError("checks must not be empty")
    n_true = sum(bool(v) for v in checks.values())
    if n_true == len(checks):
        return "reproduced"
    if 2 * n_true >= len(checks):
        return "partly"
    return "not reproduced"


# ---------------------------------------------------------------------------------------------
# C1–C3: stiffness
# ---------------------------------------------------------------------------------------------
def _loss(healthy: Any, cracked: Any) -> tuple[float, float]:
    """(mean loss, minimum loss) of a cracked table against the healthy one [fraction]."""
    mean = 1.0 - float(cracked.mean) / float(healthy.mean)
    low = 1.0 - float(np.min(cracked.stiffness)) / float(np.min(healthy.stiffness))
    return mean, low


def stiffness_claims(
    healthy: Any,
    by_depth: Mapping[float, Any],
    by_angle: Mapping[float, Any],
    *,
    angle_depth: float = 1e-3,
    depth_angle_deg: float = 20.0,
) -> tuple[ClaimResult, ClaimResult, ClaimResult]:
    """C1–C3 from the stiffness tables of Fig. 5.

    Parameters
    ----------
    healthy : StiffnessTable
        q = 0.
    by_depth : mapping float → StiffnessTable
        Crack depth [m] → table at ν = ``depth_angle_deg`` (Table 2: 1, 2, 3 mm).
    by_angle : mapping float → StiffnessTable
        Crack angle [deg] → table at q = ``angle_depth`` (Table 3: 15°, 30°, 50°).
    angle_depth : float
        Depth of the angle cases [m].
    depth_angle_deg : float
        Angle of the depth cases [deg].
    """
    depths = sorted(by_depth)
    angles = sorted(by_angle)
    d_loss = [(q, *_loss(healthy, by_depth[q])) for q in depths]
    a_loss = [(a, *_loss(healthy, by_angle[a])) for a in angles]

    # C1
    mean_d = [0.0] + [m for _, m, _ in d_loss]
    min_d = [0.0] + [m for _, _, m in d_loss]
    steps_mean = np.diff(mean_d)
    steps_min = np.diff(min_d)
    c1_checks = {
        "falls with depth (mean and minimum)": bool(
            np.all(steps_mean > 0) and np.all(steps_min > 0)
        ),
        "falls ever faster (each step larger)": bool(
            np.all(np.diff(steps_mean) > 0) and np.all(np.diff(steps_min) > 0)
        ),
        "fastest beyond 2 mm": bool(steps_min[-1] == steps_min.max()),
    }
    c1 = _result(
        CLAIMS["C1"],
        "Revolution-mean TVMS loss "
        + ", ".join(f"{m * 100:.3f} % at q = {q * 1e3:g} mm" for q, m, _ in d_loss)
        + "; loss of the minimum (the cracked tooth in mesh) "
        + ", ".join(f"{m * 100:.2f} %" for _, _, m in d_loss)
        + f" (ν = {depth_angle_deg:g}°); steps of the minimum loss "
        + ", ".join(f"{s * 100:.2f}" for s in steps_min)
        + " %.",
        {
            "depth_m": depths,
            "mean_loss": [m for _, m, _ in d_loss],
            "minimum_loss": [m for _, _, m in d_loss],
            "healthy_mean_N_per_m": float(healthy.mean),
            "healthy_min_N_per_m": float(np.min(healthy.stiffness)),
            "checks": c1_checks,
        },
        verdict_from_checks(c1_checks),
        "The compliance of the cracked section grows like 1/h_c1³ as the ligament h_c1 = h_r − "
        "q sin ν thins, so each millimetre of depth costs more than the last.",
    )

    # C2
    mean_a = [m for _, m, _ in a_loss]
    min_a = [m for _, _, m in a_loss]
    per_deg = [
        (min_a[i + 1] - min_a[i]) / (angles[i + 1] - angles[i]) for i in range(len(angles) - 1)
    ]
    per_deg_mean = [
        (mean_a[i + 1] - mean_a[i]) / (angles[i + 1] - angles[i]) for i in range(len(angles) - 1)
    ]
    c2_checks = {
        "falls with angle (mean and minimum)": bool(
            np.all(np.diff(mean_a) > 0) and np.all(np.diff(min_a) > 0) and min_a[0] > 0
        ),
        "ever more slowly (loss per degree shrinks)": bool(
            len(per_deg) > 0 and np.all(np.diff(per_deg) < 0)
        ),
    }
    c2 = _result(
        CLAIMS["C2"],
        "Loss of the minimum "
        + ", ".join(f"{m * 100:.2f} % at ν = {a:g}°" for a, _, m in a_loss)
        + f" (q = {angle_depth * 1e3:g} mm); per degree between the cases "
        + ", ".join(f"{p * 100:.4f}" for p in per_deg)
        + " %/° (mean: "
        + ", ".join(f"{p * 100:.4f}" for p in per_deg_mean)
        + " %/°).",
        {
            "angle_deg": angles,
            "mean_loss": mean_a,
            "minimum_loss": min_a,
            "minimum_loss_per_degree": per_deg,
            "mean_loss_per_degree": per_deg_mean,
            "checks": c2_checks,
        },
        verdict_from_checks(c2_checks),
        "The order holds, but the loss per degree does not shrink: the penetration q sin ν "
        "does grow ever more slowly with ν (sin ν flattens), but the section compliance is "
        "convex in the remaining ligament (∝ 1/h³ for bending), and the two effects nearly "
        "cancel, so the stiffness falls at an almost constant, slightly rising rate per degree. "
        "A slowing fall would need a compliance linear in the penetration.",
    )

    # C3
    depth_effect = d_loss[-1][2]
    angle_effect = a_loss[-1][2] - a_loss[0][2]
    c3_checks = {"depth effect larger than angle effect": bool(depth_effect > angle_effect)}
    c3 = _result(
        CLAIMS["C3"],
        f"q 0 → {depths[-1] * 1e3:g} mm lowers the minimum by {depth_effect * 100:.2f} % "
        f"(mean {d_loss[-1][1] * 100:.3f} %); ν {angles[0]:g}° → {angles[-1]:g}° at q = "
        f"{angle_depth * 1e3:g} mm lowers it by {angle_effect * 100:.2f} % (mean "
        f"{(a_loss[-1][1] - a_loss[0][1]) * 100:.3f} %).",
        {
            "depth_effect_minimum": depth_effect,
            "angle_effect_minimum": angle_effect,
            "depth_effect_mean": d_loss[-1][1],
            "angle_effect_mean": a_loss[-1][1] - a_loss[0][1],
            "checks": c3_checks,
        },
        verdict_from_checks(c3_checks),
        "The penetration q sin ν grows linearly with q but only through sin ν with the angle.",
    )
    return c1, c2, c3


# ---------------------------------------------------------------------------------------------
# sweeps
# ---------------------------------------------------------------------------------------------
def point_summary(point: Any) -> dict[str, Any]:
    """A :class:`~gearfault.simulator.sweep.SweepPoint` as the summary
    :func:`~gearfault.reproduce.calibration.state_matches` reads."""
    if not point.ok:
        return {"state": "failed"}
    return {
        "state": point.state,
        "mesh_period": point.mesh_period or None,
        "revolution_period": point.revolution_period or None,
        "lyapunov": float(point.lyapunov),
    }


def _label(point: Any) -> str:
    if not point.ok:
        return "failed"
    if point.state == "periodic":
        k = int(point.mesh_period)
        if k < 21 or k % 21:
            return f"period-{k}"
        return f"revolution period-{int(point.revolution_period)}"
    return str(point.state)


def model_intervals(points: Sequence[Any]) -> list[dict[str, Any]]:
    """Contiguous runs of the same motion label along a branch: ``[{label, low, high, n}]``
    (labels ``period-k`` in mesh periods, ``revolution period-k`` when the mesh period is a
    multiple of 21 (z₁), ``quasi-periodic``,
    ``chaotic``, ``failed``; values in the sweep's SI unit)."""
    out: list[dict[str, Any]] = []
    for p in sorted(points, key=lambda p: p.value):
        lab = _label(p)
        if out and out[-1]["label"] == lab:
            out[-1]["high"] = float(p.value)
            out[-1]["n"] += 1
        else:
            out.append({"label": lab, "low": float(p.value), "high": float(p.value), "n": 1})
    return out


def _merged(points: Sequence[Any], predicate: Any) -> list[tuple[float, float]]:
    spans: list[tuple[float, float]] = []
    prev = False
    for p in sorted(points, key=lambda p: p.value):
        hit = bool(predicate(p))
        if hit and prev:
            spans[-1] = (spans[-1][0], float(p.value))
        elif hit:
            spans.append((float(p.value), float(p.value)))
        prev = hit
    return spans


def window_agreement(sweep: Any, claim: Claim) -> dict[str, Any]:
    """Fraction of sweep points in each stated window whose state is the stated one.

    Returns ``{"windows": [{low, high, text, per_depth: {depth: {expected, n, matched,
    fraction}}}], "agreement": mean fraction}``.
    """
    windows = []
    fractions = []
    for w in claim.windows:
        per_depth: dict[str, Any] = {}
        for depth in sweep.crack_depths:
            expected = w.healthy if depth == 0.0 else w.cracked
            pts = [p for p in sweep.branch(depth) if w.contains(p.value)]
            if expected is None or not pts:
                continue
            matched = sum(state_matches(point_summary(p), expected) for p in pts)
            frac = matched / len(pts)
            fractions.append(frac)
            per_depth[f"{depth:g}"] = {
                "expected": expected,
                "n": len(pts),
                "matched": matched,
                "fraction": frac,
            }
        windows.append({"low": w.low, "high": w.high, "text": w.text, "per_depth": per_depth})
    agreement = float(np.mean(fractions)) if fractions else math.nan
    return {"windows": windows, "agreement": agreement}


def _fmt_value(parameter: str, v: float) -> str:
    if parameter in ("backlash", "error_amplitude"):
        return f"{v:.3g} m"
    if parameter == "speed":
        return f"{v * 60 / (2 * math.pi):.5g} r/min"
    return f"{v:.4g}"


def _fmt_spans(parameter: str, spans: Sequence[tuple[float, float]]) -> str:
    if not spans:
        return "none"
    return ", ".join(f"[{_fmt_value(parameter, a)}, {_fmt_value(parameter, b)}]" for a, b in spans)


def window_claim(sweep: Any, claim_id: str, explanation: str = "") -> ClaimResult:
    """A window claim (C6, C9, C10) from its bifurcation sweep.

    The numbers hold the agreement per window and depth, and the model's own chaos windows,
    period-doubling ranges (healthy) and, per depth, the contiguous state intervals.
    """
    c = CLAIMS[claim_id]
    parameter = c.parameter
    if parameter is None or not c.windows:
        raise ValueError(f"{claim_id} is not a window claim; use C6, C9 or C10")
    if sweep.parameter != parameter:
        raise ValueError(f"{claim_id} needs a {parameter} sweep, got a {sweep.parameter} sweep")
    agree = window_agreement(sweep, c)
    numbers: dict[str, Any] = {"agreement": agree["agreement"], "windows": agree["windows"]}
    chaos: dict[str, Any] = {}
    doubled: dict[str, Any] = {}
    intervals: dict[str, Any] = {}
    for depth in sweep.crack_depths:
        pts = sweep.branch(depth)
        key = f"{depth:g}"
        chaos[key] = _merged(pts, lambda p: p.ok and p.state == "chaotic")
        if depth == 0.0:
            doubled[key] = _merged(
                pts,
                lambda p: p.ok and p.state == "periodic" and p.mesh_period in (2, 4, 8, 16, 32),
            )
        else:
            doubled[key] = _merged(
                pts,
                lambda p: p.ok and p.state == "periodic" and p.revolution_period in (2, 4, 8, 16),
            )
        intervals[key] = model_intervals(pts)
    numbers["chaos_windows"] = chaos
    numbers["doubling_ranges"] = doubled
    numbers["intervals"] = intervals
    healthy_first = None
    h = sweep.branch(0.0) if 0.0 in sweep.crack_depths else ()
    for p in sorted(h, key=lambda p: p.value):
        if not (p.ok and p.state == "periodic" and p.mesh_period == 1):
            healthy_first = float(p.value)
            break
    numbers["healthy_first_departure_from_period_1"] = healthy_first
    lines = [
        f"agreement {agree['agreement']:.2f} over the stated windows "
        + "; ".join(
            f"[{_fmt_value(parameter, w['low'])}, "
            + ("∞" if not math.isfinite(w["high"]) else _fmt_value(parameter, w["high"]))
            + "] "
            + ", ".join(
                f"q={float(d) * 1e3:g} mm {v['matched']}/{v['n']}"
                for d, v in w["per_depth"].items()
            )
            for w in agree["windows"]
        )
    ]
    for depth in sweep.crack_depths:
        key = f"{depth:g}"
        lines.append(
            f"q = {depth * 1e3:g} mm: chaos in {_fmt_spans(parameter, chaos[key])}"
            + (
                f"; period doubling in {_fmt_spans(parameter, doubled[key])}"
                if doubled[key]
                else ""
            )
        )
    if healthy_first is not None and parameter == "backlash":
        lines.append(f"healthy leaves period-1 first at {_fmt_value(parameter, healthy_first)}")
    verdict = verdict_from_agreement(agree["agreement"])
    return _result(c, ". ".join(lines) + ".", numbers, verdict, explanation)


# ---------------------------------------------------------------------------------------------
# responses: spectra, sidebands, impacts
# ---------------------------------------------------------------------------------------------
def line_levels(response: Any, dof: str = "y1", sidebands: int = 3) -> dict[str, float]:
    """Spectral lines of one response around the first mesh harmonic.

    The record covers whole revolutions, so the lines n·f_m ± m·f_r fall on FFT bins
    (boxcar window, no leakage for periodic motion).  Returns the carrier amplitude [m], the
    largest sideband ratio (max over m = 1…``sidebands`` of |A(f_m ± m f_r)| / A(f_m)), the
    mean sideband ratio, the floor ratio (median of the bins in f_m ± (sidebands + 0.5) f_r
    that are not sideband lines, over A(f_m)) and the sideband-to-floor ratio [dB], capped at
    :data:`CONTRAST_CAP_DB`.
    """
    from gearfault.plots.response import amplitude_spectrum

    x = response.displacement(dof)
    if x.size < 16:
        raise ValueError("the response holds no time series; simulate with store_series=True")
    freq, amp = amplitude_spectrum(x - np.mean(x), response.sample_interval)
    df = freq[1] - freq[0]
    f_m = response.mesh_frequency
    f_r = response.rotation_frequency

    def at(f: float) -> float:
        return float(amp[round(f / df)])

    carrier = at(f_m)
    sb = [at(f_m + s * m * f_r) for m in range(1, sidebands + 1) for s in (-1, 1)]
    lo = round((f_m - (sidebands + 0.5) * f_r) / df)
    hi = round((f_m + (sidebands + 0.5) * f_r) / df)
    line_bins = {round((f_m + m * f_r) / df) for m in range(-sidebands, sidebands + 1)}
    floor_bins = [k for k in range(lo, hi + 1) if k not in line_bins]
    floor = float(np.median(amp[floor_bins])) if floor_bins else math.nan
    ratio = max(sb) / carrier if carrier > 0 else math.nan
    mean_ratio = float(np.mean(sb)) / carrier if carrier > 0 else math.nan
    if np.mean(sb) <= 0:
        contrast = 0.0
    elif floor > 0:
        contrast = min(CONTRAST_CAP_DB, 20.0 * math.log10(float(np.mean(sb)) / floor))
    else:
        contrast = CONTRAST_CAP_DB
    return {
        "carrier_m": carrier,
        "max_sideband_ratio": ratio,
        "mean_sideband_ratio": mean_ratio,
        "floor_ratio": floor / carrier if carrier > 0 else math.nan,
        "sideband_to_floor_db": contrast,
        "rms_m": float(np.sqrt(np.mean((x - np.mean(x)) ** 2))),
    }


def impact_spacing(response: Any) -> dict[str, float]:
    """Times of the largest mesh force in each pinion revolution and their spacing [s]."""
    t = response.time
    f = response.mesh_force
    T = 1.0 / response.rotation_frequency
    if t.size < 4:
        raise ValueError("the response holds no time series")
    rev = np.floor((t - t[0]) / T + 1e-9).astype(int)
    times = []
    for k in range(int(rev.max()) + 1):
        sel = np.flatnonzero(rev == k)
        if sel.size:
            times.append(float(t[sel[np.argmax(f[sel])]]))
    d = np.diff(times)
    phase = np.mod(np.asarray(times) - t[0], T)
    return {
        "revolution_period_s": T,
        "mean_spacing_s": float(np.mean(d)) if d.size else math.nan,
        "spacing_std_s": float(np.std(d)) if d.size else math.nan,
        "phase_std_s": float(np.std(phase)) if phase.size else math.nan,
        "contact_loss_fraction": float(np.mean(response.contact_loss)),
    }


def claim_c7(
    cracked: Any, healthy: Any, cracked_state: Mapping[str, Any], healthy_state: Mapping[str, Any]
) -> ClaimResult:
    """C7 at b = 1e-5 m, q = 3 mm: regular, impacts once per revolution, sidebands.

    Parameters
    ----------
    cracked, healthy : Response
        Responses with time series over whole revolutions.
    cracked_state, healthy_state : mapping
        Summaries (``state``, ``mesh_period``, ``revolution_period``) of the same runs.
    """
    imp = impact_spacing(cracked)
    lc = line_levels(cracked)
    lh = line_levels(healthy)
    T = imp["revolution_period_s"]
    checks = {
        "cracked regular (periodic at the revolution strobe)": state_matches(
            cracked_state, "regular"
        )
        and cracked_state.get("revolution_period") == 1,
        "largest mesh force once per revolution (spacing = 1/f_r within 2 %)": bool(
            abs(imp["mean_spacing_s"] - T) <= 0.02 * T and imp["spacing_std_s"] <= 0.02 * T
        ),
        "sidebands f_m ± m f_r at least 10× the healthy ones": bool(
            lc["max_sideband_ratio"] >= 10.0 * max(lh["max_sideband_ratio"], 1e-12)
        ),
    }
    model = (
        f"cracked: {cracked_state.get('state')} (mesh period {cracked_state.get('mesh_period')}, "
        f"revolution period {cracked_state.get('revolution_period')}); healthy: "
        f"{healthy_state.get('state')} (mesh period {healthy_state.get('mesh_period')}). Largest "
        f"mesh force every {imp['mean_spacing_s'] * 1e3:.4f} ms (±{imp['spacing_std_s'] * 1e3:.2g}"
        f" ms; 1/f_r = {T * 1e3:.4f} ms). Largest sideband f_m ± m f_r (m ≤ 3): "
        f"{lc['max_sideband_ratio']:.3g} of the carrier cracked vs {lh['max_sideband_ratio']:.2g} "
        f"healthy; sideband-to-floor {lc['sideband_to_floor_db']:.1f} dB"
        + (
            " (the cap: clean periodic lines)"
            if lc["sideband_to_floor_db"] >= CONTRAST_CAP_DB
            else ""
        )
        + "; contact loss "
        f"{imp['contact_loss_fraction'] * 100:.1f} % of the time."
    )
    return _result(
        CLAIMS["C7"],
        model,
        {"impacts": imp, "cracked_lines": lc, "healthy_lines": lh, "checks": checks},
        verdict_from_checks(checks),
        "The crack makes the mesh stiffness periodic over one pinion revolution; a regular "
        "response then repeats once per revolution only if the motion locks to that forcing; "
        "where the sub-claim fails the motion has left the regular regime at this backlash.",
    )


def claim_c8(
    cracked: Any, healthy: Any, cracked_state: Mapping[str, Any], healthy_state: Mapping[str, Any]
) -> ClaimResult:
    """C8 at b = 4.5e-5 m: both chaotic and indistinguishable (RMS, sideband levels)."""
    lc = line_levels(cracked)
    lh = line_levels(healthy)
    rms_diff = abs(lc["rms_m"] - lh["rms_m"]) / lh["rms_m"]
    sb_ratio = lc["mean_sideband_ratio"] / lh["mean_sideband_ratio"]
    checks = {
        "healthy chaotic": healthy_state.get("state") == "chaotic",
        "cracked chaotic": cracked_state.get("state") == "chaotic",
        "RMS of y₁ within 10 %": bool(rms_diff <= 0.10),
        "sideband level within a factor 2": bool(0.5 <= sb_ratio <= 2.0),
    }
    model = (
        f"healthy {healthy_state.get('state')} (λ = {healthy_state.get('lyapunov', math.nan):.4g}"
        f" 1/s), cracked {cracked_state.get('state')} (λ = "
        f"{cracked_state.get('lyapunov', math.nan):.4g} 1/s); RMS of y₁ {lh['rms_m'] * 1e6:.3g} vs"
        f" {lc['rms_m'] * 1e6:.3g} µm ({rms_diff * 100:.1f} % apart); mean sideband level "
        f"{lh['mean_sideband_ratio']:.3g} vs {lc['mean_sideband_ratio']:.3g} of the carrier "
        f"(ratio {sb_ratio:.2f}); sideband-to-floor {lh['sideband_to_floor_db']:.1f} vs "
        f"{lc['sideband_to_floor_db']:.1f} dB."
    )
    return _result(
        CLAIMS["C8"],
        model,
        {
            "healthy_lines": lh,
            "cracked_lines": lc,
            "rms_relative_difference": rms_diff,
            "sideband_level_ratio": sb_ratio,
            "checks": checks,
        },
        verdict_from_checks(checks),
        "With a positive exponent the broadband response of the chaotic attractor is much "
        "larger than the once-per-revolution modulation of the cracked tooth; "
        + (
            "where a sub-claim fails, the motion at this backlash is not chaotic in the model."
            if not (checks["healthy chaotic"] and checks["cracked chaotic"])
            else "both motions are chaotic here, but the cracked run's sidebands stand "
            f"{sb_ratio:.2g}× the healthy ones: over this record the crack's once-per-revolution "
            "modulation still shows above the chaotic floor."
            if not checks["sideband level within a factor 2"]
            else "the two are indistinguishable in the model too."
        ),
    )


def claim_c4(
    sweep: Any, *, low_fraction: float = 1.0 / 3.0, high_fraction: float = 2.0 / 3.0
) -> ClaimResult:
    """C4 from the speed sweep: crack effect on the mesh-strobe scatter, low vs high speed.

    The crack effect at a speed is the spread (peak-to-peak) of the cracked branch's mesh
    strobes of y₁ minus the healthy branch's [m].  Low speeds are the lowest ``low_fraction``
    of the swept range, high speeds the top ``1 − high_fraction``.
    """
    c = CLAIMS["C4"]
    if sweep.parameter != "speed":
        raise ValueError(f"C4 needs a speed sweep, got {sweep.parameter}")
    w = np.sort(np.asarray(sweep.values))
    lo_edge = w[0] + low_fraction * (w[-1] - w[0])
    hi_edge = w[0] + high_fraction * (w[-1] - w[0])
    healthy = {p.value: p for p in sweep.branch(0.0)}
    low_p1 = [
        healthy[v].ok and healthy[v].state == "periodic" and healthy[v].mesh_period == 1
        for v in healthy
        if v <= lo_edge
    ]

    def spread(p: Any) -> float:
        return float(np.ptp(p.mesh_y1)) if p.ok and p.mesh_y1.size else math.nan

    effects: dict[str, dict[str, float]] = {}
    high_regular: dict[str, float] = {}
    for depth in sweep.crack_depths:
        if depth == 0.0:
            continue
        low, high, reg = [], [], []
        for p in sweep.branch(depth):
            h = healthy.get(p.value)
            if h is None:
                continue
            e = spread(p) - spread(h)
            if p.value <= lo_edge:
                low.append(e)
            elif p.value >= hi_edge:
                high.append(e)
                reg.append(p.ok and p.state == "periodic" and p.mesh_period >= 21)
        effects[f"{depth:g}"] = {
            "low_speed_median_m": float(np.nanmedian(low)) if low else math.nan,
            "high_speed_median_m": float(np.nanmedian(high)) if high else math.nan,
        }
        high_regular[f"{depth:g}"] = float(np.mean(reg)) if reg else math.nan
    depths = [d for d in sweep.crack_depths if d > 0]
    highs = [effects[f"{d:g}"]["high_speed_median_m"] for d in depths]
    lows = [effects[f"{d:g}"]["low_speed_median_m"] for d in depths]
    ratio = [
        h / max(abs(lo), 1e-15) if math.isfinite(h) else math.nan
        for h, lo in zip(highs, lows, strict=True)
    ]
    deepest = effects[f"{max(depths):g}"] if depths else {}
    checks = {
        "healthy period-1 at low speed (≥ 80 % of points)": bool(low_p1 and np.mean(low_p1) >= 0.8),
        "crack effect at high speed ≥ 3× that at low speed (deepest crack)": bool(
            depths and deepest["high_speed_median_m"] >= 3.0 * abs(deepest["low_speed_median_m"])
        ),
        "high-speed crack effect grows with q": bool(
            len(highs) >= 2 and np.all(np.diff(highs) > 0)
        ),
    }
    model = (
        f"healthy period-1 at {100 * float(np.mean(low_p1)) if low_p1 else math.nan:.0f} % of "
        f"the speeds ≤ {_fmt_value('speed', lo_edge)}; extra mesh-strobe spread of y₁ from the "
        "crack (median, low → high speed): "
        + ", ".join(
            f"q = {d * 1e3:g} mm {lo * 1e6:.3g} → {h * 1e6:.3g} µm"
            for d, lo, h in zip(depths, lows, highs, strict=True)
        )
        + f"; above {_fmt_value('speed', hi_edge)} the cracked runs are regular "
        "(revolution-periodic, the paper's quasi-periodic) at "
        + ", ".join(f"{100 * high_regular[f'{d:g}']:.0f} %" for d in depths)
        + " of the speeds."
    )
    return _result(
        c,
        model,
        {
            "low_speed_edge_rad_s": float(lo_edge),
            "high_speed_edge_rad_s": float(hi_edge),
            "healthy_low_speed_period_1_fraction": float(np.mean(low_p1)) if low_p1 else None,
            "crack_effect": effects,
            "high_low_ratio": ratio,
            "high_speed_regular_fraction": high_regular,
            "intervals": {f"{d:g}": model_intervals(sweep.branch(d)) for d in sweep.crack_depths},
            "checks": checks,
        },
        verdict_from_checks(checks),
        "At low speed the mesh frequency is far below the mesh-dominated modes, the response is "
        "quasi-static and the cracked tooth only changes the static deflection during its ~4 "
        "mesh periods in contact; near and above the critical speed the dynamic amplification "
        "multiplies that once-per-revolution change.  Where the high-speed effect does not grow "
        "monotonically with q the runs at those speeds are not regular (chaotic scatter "
        "dominates the spread).",
    )


def claim_c5(
    result: Any,
    healthy_modes_hz: Sequence[float],
    cracked_modes_hz: Sequence[float],
    *,
    depth_index: int = 1,
) -> ClaimResult:
    """C5 from the waterfall: amplitude and speed of the critical speed, healthy vs cracked.

    Parameters
    ----------
    result : WaterfallResult
        With the healthy pair at depth index 0.
    healthy_modes_hz, cracked_modes_hz : sequence of float
        Natural frequencies of the linear model at the healthy and cracked mean stiffness [Hz]
        (the physical argument for the direction of the shift).
    depth_index : int
        The cracked depth compared with the healthy one.
    """
    c = CLAIMS["C5"]
    depth = result.crack_depths[depth_index]
    try:
        w_h, a_h = result.critical_speed(0)
        w_c, a_c = result.critical_speed(depth_index)
    except ValueError as exc:  # the grid holds no critical speed to compare
        why = f"cannot be judged on this speed grid: {exc}"
        return _result(c, why, {"crack_depth_m": depth, "checks": {}}, "not reproduced", why)
    rpm = 60.0 / (2.0 * math.pi)
    shifts = [(fc - fh) / fh for fh, fc in zip(healthy_modes_hz, cracked_modes_hz, strict=True)]
    checks = {
        "amplitude at the critical speed higher with the crack (by > 1 %)": bool(
            a_c > MARKED_AMPLITUDE_RATIO * a_h
        ),
        "critical speed higher with the crack (the paper's statement)": bool(w_c > w_h),
    }
    model = (
        f"critical speed {w_h * rpm:.5g} r/min (healthy, half peak-to-peak of y₁ "
        f"{a_h * 1e6:.4g} µm) vs {w_c * rpm:.5g} r/min (q = {depth * 1e3:g} mm, "
        f"{a_c * 1e6:.4g} µm): amplitude ×{a_c / a_h:.3f}, speed {100 * (w_c - w_h) / w_h:+.3f} %. "
        "Linear natural frequencies at the mean stiffness shift by "
        + ", ".join(f"{100 * s:+.3f} %" for s in shifts)
        + "."
    )
    return _result(
        c,
        model,
        {
            "healthy_critical_speed_rad_s": w_h,
            "cracked_critical_speed_rad_s": w_c,
            "healthy_critical_amplitude_m": a_h,
            "cracked_critical_amplitude_m": a_c,
            "amplitude_ratio": a_c / a_h,
            "speed_shift": (w_c - w_h) / w_h,
            "healthy_modes_hz": list(healthy_modes_hz),
            "cracked_modes_hz": list(cracked_modes_hz),
            "mode_shifts": shifts,
            "crack_depth_m": depth,
            "checks": checks,
        },
        verdict_from_checks(checks),
        "A crack only removes stiffness: with K_cracked ≤ K_healthy (a positive semi-definite "
        "difference) every natural frequency can only fall (Rayleigh quotient / Courant–Fischer "
        "min-max), and the mean-stiffness modes fall by the percentages above, so a linear or "
        "weakly nonlinear model must show the critical speed lower (or unchanged within the "
        "speed grid), never higher.  The paper's attribution of a higher critical speed to a "
        "local stiffness loss contradicts this; its larger resonance amplitude is what the "
        "model shows: the crack adds a once-per-revolution stiffness dip whose harmonics feed "
        "the resonant mode on top of the mesh-frequency excitation.",
    )


# ---------------------------------------------------------------------------------------------
# the scorecard
# ---------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Scorecard:
    """All claims with their verdicts, the defaults used, settings and timings.

    Attributes
    ----------
    claims : tuple of ClaimResult
        C1 … C10 in order.
    defaults : dict
        The operating-point defaults and per-sweep held values used [SI].
    settings : dict
        Grids, depths, run lengths, quick or full.
    timings : dict of str to float
        Wall time per stage [s].
    """

    claims: tuple[ClaimResult, ...]
    defaults: dict[str, Any]
    settings: dict[str, Any]
    timings: dict[str, float] = field(default_factory=dict)

    def claim(self, claim_id: str) -> ClaimResult:
        """The result of ``claim_id``."""
        for c in self.claims:
            if c.id == claim_id:
                return c
        raise ValueError(f"claim {claim_id!r} is not on this scorecard")

    @property
    def counts(self) -> dict[str, int]:
        """How many claims got each verdict."""
        return {v: sum(c.verdict == v for c in self.claims) for v in VERDICTS}

    def as_dict(self) -> dict[str, Any]:
        """Plain JSON-able form."""
        return {
            "format": "gearfault.scorecard",
            "format_version": 1,
            "counts": self.counts,
            "claims": [c.as_dict() for c in self.claims],
            "defaults": _plain(self.defaults),
            "settings": _plain(self.settings),
            "timings": _plain(self.timings),
        }

    def markdown(self) -> str:
        """The scorecard as Markdown."""
        counts = self.counts
        lines = [
            "# Scorecard: the seed paper's claims against the model",
            "",
            f"{counts['reproduced']} reproduced, {counts['partly']} partly, "
            f"{counts['not reproduced']} not reproduced "
            f"({'quick' if self.settings.get('quick') else 'full'} run).",
            "",
            "| claim | figures | verdict | model (numbers) |",
            "|---|---|---|---|",
        ]
        for c in self.claims:
            short = c.model if len(c.model) <= 160 else c.model[:157] + "…"
            lines.append(f"| {c.id} {c.title} | {c.figures} | **{c.verdict}** | {short} |")
        lines += ["", "## Claims", ""]
        for c in self.claims:
            lines += [
                f"### {c.id} — {c.title} (Fig. {c.figures}): {c.verdict}",
                "",
                f"*Paper:* {c.paper}",
                "",
                f"*Model:* {c.model}",
                "",
            ]
            if c.explanation:
                lines += [f"*Why:* {c.explanation}", ""]
            if c.files:
                lines += ["*Figures:* " + ", ".join(f"`{f}`" for f in c.files), ""]
        lines += ["## Defaults used", "", "```json", json.dumps(_plain(self.defaults), indent=1)]
        summary = {k: _summarise(v) for k, v in self.settings.items()}
        lines += ["```", "", "## Settings and timings", "", "```json"]
        lines += [json.dumps({"settings": summary, "timings": _plain(self.timings)}, indent=1)]
        lines += ["```", ""]
        return "\n".join(lines)

    def write(self, out_dir: str | Path) -> list[Path]:
        """Write ``scorecard.json`` and ``scorecard.md`` into ``out_dir`` (atomically)."""
        out = Path(out_dir)
        out.mkdir(parents=True, exist_ok=True)
        js, md = out / "scorecard.json", out / "scorecard.md"
        atomic_write_text(js, json.dumps(self.as_dict(), indent=1, allow_nan=False))
        atomic_write_text(md, self.markdown())
        return [js, md]

    @classmethod
    def load(cls, path: str | Path) -> dict[str, Any]:
        """Read a ``scorecard.json`` (as a plain dict)."""
        data: dict[str, Any] = json.loads(Path(path).read_text(encoding="utf-8"))
        if data.get("format") != "gearfault.scorecard":
            raise ValueError(f"{path}: not a gearfault scorecard")
        return data
