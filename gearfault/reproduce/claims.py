"""The seed paper's claims C1–C11 (MODEL_NOTES §6) as data: statements and stated windows.

Each claim of the nonlinear study names a swept parameter and windows of it in which the paper
reports a motion state for the healthy pair (q = 0) and for the cracked pair.  The windows are
used twice: by :mod:`gearfault.reproduce.calibration` (probe points of the objective) and by
:mod:`gearfault.reproduce.scorecard` (fraction of the model's sweep points that agree).

Vocabulary (MODEL_NOTES §5).  The paper calls the steady response of the cracked pair
"quasi-periodic": strobed once per mesh period it shows up to z₁ = 21 distinct points (one per
tooth); strobed once per pinion revolution it is one point.  Here that state is called
``"regular"`` for the cracked pair: periodic at the revolution strobe (period-21·k at the mesh
strobe), not chaotic.  The expected states used in windows are:

``"periodic"``
    periodic at the mesh strobe (any period);
``"period-1"``
    period-1 at the mesh strobe;
``"doubled"``
    period 2, 4, 8, … at the mesh strobe (a period-doubling cascade);
``"regular"``
    periodic at either strobe (for a cracked pair: the paper's "quasi-periodic");
``"chaotic"``
    chaotic (largest Lyapunov exponent clearly positive);
``"irregular"``
    not periodic at either strobe (chaotic or quasi-periodic).
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = [
    "CLAIMS",
    "EXPECTED_STATES",
    "SWEEP_PARAMETERS",
    "Claim",
    "Window",
    "claim",
]

EXPECTED_STATES: tuple[str, ...] = (
    "periodic",
    "period-1",
    "doubled",
    "regular",
    "chaotic",
    "irregular",
)
"""The expected-state words a :class:`Window` may use (see the module docstring)."""

SWEEP_PARAMETERS: dict[str, str] = {
    "speed": "rad/s",
    "backlash": "m",
    "error_amplitude": "m",
    "mesh_damping_ratio": "",
}
"""Fields of :class:`~gearfault.params.Operating` the paper sweeps, with their SI units."""


@dataclass(frozen=True)
class Window:
    """A range of the swept parameter with the motion state the paper reports in it.

    Attributes
    ----------
    low, high : float
        Closed range of the swept parameter [its SI unit]; ``high`` may be ``inf``.
    healthy : str or None
        Expected state of the healthy pair (one of :data:`EXPECTED_STATES`), None if the paper
        says nothing about it.
    cracked : str or None
        Expected state of the cracked pairs (q > 0), None if the paper says nothing.
    text : str
        The paper's wording for this window.
    """

    low: float
    high: float
    healthy: str | None
    cracked: str | None
    text: str

    def __post_init__(self) -> None:
        if not self.low <= self.high:
            raise ValueError(f"Window: low = {self.low!r} must be <= high = {self.high!r}")
        for name in ("healthy", "cracked"):
            value = getattr(self, name)
            if value is not None and value not in EXPECTED_STATES:
                raise ValueError(
                    f"Window.{name} = {value!r} is not allowed; choose one of {EXPECTED_STATES}"
                )

    def contains(self, value: float) -> bool:
        """Whether ``value`` [the swept parameter's SI unit] lies in the closed window."""
        return self.low <= value <= self.high


@dataclass(frozen=True)
class Claim:
    """One claim of the paper.

    Attributes
    ----------
    id : str
        ``"C1"`` … ``"C11"``.
    figures : str
        The paper's figure numbers.
    title : str
        Short name.
    statement : str
        What the paper says (condensed, its numbers kept).
    parameter : str or None
        Swept field of :class:`~gearfault.params.Operating`, None for non-sweep claims.
    windows : tuple of Window
        Stated windows of the swept parameter.
    """

    id: str
    figures: str
    title: str
    statement: str
    parameter: str | None = None
    windows: tuple[Window, ...] = ()


_INF = float("inf")

CLAIMS: dict[str, Claim] = {
    c.id: c
    for c in (
        Claim(
            "C1",
            "5",
            "stiffness vs crack depth",
            "The TVMS falls as the crack depth q grows 0 → 3 mm (ν = 20°), and falls faster "
            "beyond 2 mm.",
        ),
        Claim(
            "C2",
            "5",
            "stiffness vs crack angle",
            "The TVMS falls as the crack angle ν grows 15° → 50° (q = 1 mm), ever more slowly.",
        ),
        Claim(
            "C3",
            "5",
            "depth vs angle",
            "The crack depth matters more than the crack angle.",
        ),
        Claim(
            "C4",
            "6",
            "speed sweep",
            "Little crack effect on the motion state at low speed; at high speed the crack turns "
            "period-1 motion quasi-periodic, more so as q grows.",
            "speed",
        ),
        Claim(
            "C5",
            "7",
            "waterfall",
            "The crack raises the vibration amplitude at the critical speed; the paper also says "
            "the cracked system's critical speed is slightly higher.",
            "speed",
        ),
        Claim(
            "C6",
            "8–9",
            "backlash sweep at 10 000 r/min",
            "With the crack, periodic → quasi-periodic in b ∈ [0, 1.2e-5] m and "
            "[2.9e-5, 3.6e-5] m (the healthy system's first bifurcation vanishes); chaos in "
            "[1.75e-5, 2.80e-5] m and b > 4.25e-5 m, unchanged by the crack.",
            "backlash",
            (
                Window(0.0, 1.2e-5, "periodic", "regular", "periodic → quasi-periodic"),
                Window(1.75e-5, 2.80e-5, "chaotic", "chaotic", "chaos, unchanged by the crack"),
                Window(2.9e-5, 3.6e-5, "periodic", "regular", "periodic → quasi-periodic"),
                Window(4.25e-5, _INF, "chaotic", "chaotic", "chaos, unchanged by the crack"),
            ),
        ),
        Claim(
            "C7",
            "10",
            "b = 1e-5 m, q = 3 mm",
            "Regular response with impacts once per pinion revolution (T = 0.006 s); sidebands "
            "at n·f_m ± m·166.67 Hz around the mesh harmonics.",
            "backlash",
            (Window(1e-5, 1e-5, "periodic", "regular", "periodic impacts once per revolution"),),
        ),
        Claim(
            "C8",
            "11",
            "b = 4.5e-5 m",
            "Chaotic; healthy and cracked indistinguishable in time, spectrum and section.",
            "backlash",
            (Window(4.5e-5, 4.5e-5, "chaotic", "chaotic", "chaos masks the crack"),),
        ),
        Claim(
            "C9",
            "12–15",
            "error-amplitude sweep",
            "For er < 2.7e-5 m period-1 motion turns quasi-periodic with the crack; for "
            "er > 2.7e-5 m chaos, unchanged by the crack.",
            "error_amplitude",
            (
                Window(0.0, 2.7e-5, "period-1", "regular", "period-1 → quasi-periodic"),
                Window(2.7e-5, _INF, "chaotic", "chaotic", "chaos, unchanged by the crack"),
            ),
        ),
        Claim(
            "C10",
            "16–20",
            "mesh-damping sweep",
            "Healthy period doubling for ζ_m ∈ [0.029, 0.036], weakened by the crack; for "
            "ζ_m < 0.03 chaos / quasi-periodic motion masks the fault; above 0.036 period-1 → "
            "quasi-periodic with the crack; at ζ_m = 0.05 the fault sidebands are sharp.",
            "mesh_damping_ratio",
            (
                Window(0.0, 0.029, "irregular", "irregular", "chaos / quasi-periodic"),
                Window(0.029, 0.036, "doubled", None, "healthy period doubling"),
                Window(0.036, _INF, "period-1", "regular", "period-1 → quasi-periodic"),
            ),
        ),
        Claim(
            "C11",
            "22–23",
            "DBSCAN on sections",
            "MinPts = 5, Eps tuned on healthy sections: at b = 1e-5 m one period-1 cluster plus "
            "fault noise moving farther out as q grows; at b = 2e-5 m period clusters, fault "
            "noise and chaotic noise told apart.",
            "backlash",
        ),
    )
}
"""The claims by id (MODEL_NOTES §6); C11 (DBSCAN) belongs to the diagnosis area."""


def claim(claim_id: str) -> Claim:
    """The claim ``claim_id`` ("C1" … "C11"); ValueError naming the allowed ids otherwise."""
    try:
        return CLAIMS[claim_id]
    except KeyError:
        raise ValueError(f"claim = {claim_id!r} is unknown; allowed {', '.join(CLAIMS)}") from None
