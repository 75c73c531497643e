"""Physical explanations of the claims that the model does not (fully) reproduce.

The motion states of the paper's sweeps are set by the contact regime of the tooth pair:
no separation (linear, period-1), drive-flank separation only (single-sided impacts; the
clearance is then irrelevant: shifting b only shifts the mean deflection), or back-flank
contact as well (double-sided impacts).  :func:`contact_regime` measures that regime along a
sweep (fraction of time with the teeth apart, fraction in back-flank contact, deepest
excursion into the clearance), and the ``explain_*`` functions turn those numbers and the
sweep's own chaos windows into a few sentences.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

from gearfault.params import IntegrationOptions, Operating

__all__ = [
    "contact_regime",
    "explain_c4",
    "explain_c5",
    "explain_c6",
    "explain_c9",
    "explain_c10",
]

BACK_CONTACT_LIMIT = 1e-3
"""Back-flank contact below this fraction of the time counts as none [dimensionless]."""


def contact_regime(
    operatings: Sequence[Operating],
    values: Sequence[float],
    table: Any,
    options: IntegrationOptions,
) -> list[dict[str, float]]:
    """Contact regime of the healthy pair at each operating point.

    Parameters
    ----------
    operatings : sequence of Operating
        The operating points (one per swept value).
    values : sequence of float
        The swept values [SI] (recorded beside the numbers).
    table : StiffnessTable
        Healthy stiffness table.
    options : IntegrationOptions
        Run length (the series is kept every 2nd step).

    Returns
    -------
    list of dict
        ``value``, ``contact_loss`` (fraction of time with |δ| ≤ b), ``back_contact``
        (fraction with δ < −b), ``min_deflection_m`` (smallest δ [m]), ``y1_peak_to_peak_m``.
    """
    import dataclasses

    import numpy as np

    from gearfault.params import paper_pair
    from gearfault.simulator.dynamics import SimulationDiverged, simulate

    opts = dataclasses.replace(options, keep_every=2, store_series=True)
    out = []
    for op, v in zip(operatings, values, strict=True):
        try:
            r = simulate(paper_pair(), op, table, opts)
        except SimulationDiverged:
            continue
        out.append(
            {
                "value": float(v),
                "contact_loss": r.contact_loss_fraction(),
                "back_contact": r.back_impact_fraction(),
                "min_deflection_m": float(np.min(r.mesh_deflection)),
                "y1_peak_to_peak_m": float(np.ptp(r.y1)),
            }
        )
    return out


def _back_contact_end(regime: Sequence[Mapping[str, float]]) -> float | None:
    """Smallest value from which no back-flank contact occurs any more."""
    end = None
    for row in sorted(regime, key=lambda r: r["value"]):
        if row["back_contact"] < BACK_CONTACT_LIMIT:
            if end is None:
                end = row["value"]
        else:
            end = None
    return end


def _back_contact_start(regime: Sequence[Mapping[str, float]]) -> float | None:
    for row in sorted(regime, key=lambda r: r["value"]):
        if row["back_contact"] >= BACK_CONTACT_LIMIT:
            return row["value"]
    return None


def _loss_start(regime: Sequence[Mapping[str, float]]) -> float | None:
    for row in sorted(regime, key=lambda r: r["value"]):
        if row["contact_loss"] > BACK_CONTACT_LIMIT or row["back_contact"] > BACK_CONTACT_LIMIT:
            return row["value"]
    return None


def _um(v: float | None) -> str:
    return "—" if v is None else f"{v * 1e6:.3g} µm"


def _spans(spans: Sequence[Sequence[float]], unit: str = "µm") -> str:
    if not spans:
        return "none"
    scale = 1e6 if unit == "µm" else 1.0
    return ", ".join(f"[{a * scale:.3g}, {b * scale:.3g}] {unit}".rstrip() for a, b in spans)


def explain_c6(numbers: Mapping[str, Any], regime: Sequence[Mapping[str, float]]) -> str:
    """Why the backlash windows differ (C6)."""
    end = _back_contact_end(regime)
    first = sorted(regime, key=lambda r: r["value"])
    chaos = numbers.get("chaos_windows", {}).get("0", [])
    back0 = first[0]["back_contact"] if first else math.nan
    deepest = min((r["min_deflection_m"] for r in regime), default=math.nan)
    text = (
        "The backlash acts only through back-flank contact: as long as the free flight after a "
        "separation does not reach the back flank (δ < −b), a larger b only shifts the mean "
        "deflection and the motion is the same for every b.  In the model the healthy pair is "
        f"in back-flank contact {100 * back0:.0f} % of the time at b = 0 "
        "(double-sided impacts; a period-1 impact orbit), and the back-flank contacts die out "
        f"at b ≈ {_um(end)} (deepest excursion δ = {_um(deepest)}); from there on the motion is "
        "b-independent single-sided impacting, chaotic at these held values — the paper's chaos "
        "for b > 4.25e-5 m, unchanged by the crack.  The healthy chaos windows are "
        f"{_spans(chaos)}.  The paper's periodic window b ∈ [29, 36] µm falls where the back-"
        "flank contacts fade into grazing contacts: near a graze the stroboscopic map has a "
        "non-smooth correction (of order 3/2 in the distance from grazing, for a contact force "
        "that is continuous with a stiffness jump), so contacts switch on and off with small "
        "changes and periodic orbits are easily destroyed; the model shows at most short "
        "periodic islands there.  A periodic window in that range would need an impact "
        "orbit whose back-flank graze repeats every mesh period, which the model does not have "
        "at these held values."
    )
    return text


def explain_c9(numbers: Mapping[str, Any], regime: Sequence[Mapping[str, float]]) -> str:
    """Why the error-amplitude windows differ (C9)."""
    loss = _loss_start(regime)
    back = _back_contact_start(regime)
    chaos = numbers.get("chaos_windows", {}).get("0", [])
    return (
        "The error amplitude is the forcing of the mesh: below the separation threshold the "
        "response is linear and period-1; the teeth start to separate at er₁ ≈ "
        f"{_um(loss)} and reach the back flank at er₁ ≈ {_um(back)}.  The model's healthy "
        f"chaos windows are {_spans(chaos)}: chaos comes with the grazing of the back flank, "
        "so its onset moves with the held backlash (and, through the static deflection, with "
        "the torque).  Where the windows disagree, the held values put that grazing elsewhere "
        "than the paper's 2.7e-5 m, or large double-sided impact orbits lock back to period-1."
    )


def explain_c10(numbers: Mapping[str, Any], regime: Sequence[Mapping[str, float]]) -> str:
    """Why the damping windows differ (C10)."""
    doubling = numbers.get("doubling_ranges", {}).get("0", [])
    chaos = numbers.get("chaos_windows", {}).get("0", [])
    back = [r["back_contact"] for r in regime]
    mean_back = sum(back) / len(back) if back else math.nan
    return (
        "The mesh damping only damps the mesh-dominated part of each mode: the mode next to "
        "the mesh frequency at 10 000 r/min (3461 Hz, pinion bearing and torsion) carries ~6 % "
        "of its strain energy in the mesh, so its damping is mostly the bearings' ζ_b, which "
        "the paper does not give.  With double-sided impacts throughout (back-flank contact "
        f"{100 * mean_back:.0f} % of the time on average) the model goes period-1 → period-2 → "
        f"chaos as ζ_m falls: period doubling in {_spans(doubling, '')} and chaos in "
        f"{_spans(chaos, '')}.  Where the windows disagree the cascade sits at other ζ_m than "
        "the paper's 0.029–0.036 (its position follows the forcing er₁ and the bearing "
        "damping), or the sidebands at ζ_m = 0.05 / 0.005 are not as sharp / masked as stated."
    )


def explain_c4(numbers: Mapping[str, Any]) -> str:
    """Why the speed-sweep claim is not (fully) reproduced (C4)."""
    return (
        "At low speed the mesh frequency lies far below the mesh-dominated modes, the response "
        "is quasi-static and the cracked tooth only changes the static deflection during its "
        "≈ 4 mesh periods in contact; near the critical speed (≈ 9 900 r/min, the 3461 Hz mode) "
        "the dynamic amplification multiplies that once-per-revolution change.  Where the "
        "high-speed crack effect does not grow monotonically with q, the runs at those speeds "
        "are chaotic (double-sided impacts near resonance) and the chaotic spread of the "
        "mesh-strobe points, not the crack, sets the scatter."
    )


def explain_c5(numbers: Mapping[str, Any]) -> str:
    """Why the waterfall claim is not (fully) reproduced (C5)."""
    if "speed_shift" not in numbers:  # claim_c5 found no critical speed inside the grid
        return (
            "The waterfall's speed grid holds no critical speed to compare: the largest "
            "amplitude lies at an end of the grid, where the response may still be rising; "
            "widen the speed range past it."
        )
    ratio = float(numbers.get("amplitude_ratio", math.nan))
    shift = float(numbers.get("speed_shift", math.nan))
    modes = numbers.get("mode_shifts", [])
    largest = min(modes) if modes else math.nan
    return (
        "A crack only removes stiffness: with K_cracked ≤ K_healthy (a positive semi-definite "
        "difference) no natural frequency can rise (Courant–Fischer min-max); the mean-stiffness "
        f"modes fall by up to {100 * abs(largest):.2f} %, so the critical speed can only fall or "
        f"stay within the speed grid (model: {100 * shift:+.3f} %).  The paper's higher critical "
        "speed contradicts its own explanation (a local stiffness loss).  The amplitude at the "
        f"critical speed changes by ×{ratio:.3f}: near resonance the amplitude is limited by "
        "tooth separation and impacts, not by the stiffness or the mesh damping (which the "
        "crack lowers by only ≈ 0.3 %, ∝ √k), and the once-per-revolution stiffness dip of one "
        "tooth in 21 spreads its energy into sidebands instead of adding to the resonant line."
    )
