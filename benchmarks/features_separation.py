"""Which condition indicators separate healthy from faulty, and how well (effect sizes).

Two studies, each printing Markdown tables (copied into ``docs/notes/features.md``):

``--real``  the SpectraQuest recordings in ``../shared/data/spectraquest-gfd`` (healthy
            ``h30hzL`` vs broken tooth ``b30hzL``, L = 0 … 80 % load).  No sampling rate and no
            tachometer: the revolution period is estimated from channel a1 of each file
            (searched from 320 samples up), the record is cut into windows of
            ``--window-revs`` periods, and every window's indicators are computed with
            ``--teeth`` mesh orders per period and sidebands ``--spacing`` orders apart.  Per
            load and indicator: AUC = P(broken window > healthy window) (Mann–Whitney) and
            Cohen's d = (mean_b − mean_h) / pooled SD.
``--sim``   the simulator: healthy vs cracked pinion (q = 0.5 … 3 mm, ν = 20°) in two regular
            (period-one) regimes; the signal is the pinion bearing acceleration (and the
            transmission error), with white measurement noise of ``--noise`` × the healthy
            RMS added independently per run, so windows vary as measured ones do.

Usage: ``python benchmarks/features_separation.py --real --sim [--window-revs 4]``
"""

from __future__ import annotations

import argparse
import math
import time
from pathlib import Path

import numpy as np

from gearfault.features.indicators import INDICATOR_NAMES

DATA = Path(__file__).resolve().parents[1] / ".." / "shared" / "data" / "spectraquest-gfd"
LOADS = (0, 20, 40, 60, 80)
EXTRA = ("raw_rms", "raw_kurtosis", "raw_crest_factor", "synchronous_fraction")


def auc(healthy: np.ndarray, faulty: np.ndarray) -> float:
    """P(faulty > healthy) + ½ P(tie): the Mann–Whitney AUC."""
    h = np.asarray(healthy)[:, None]
    f = np.asarray(faulty)[None, :]
    return float(np.mean((f > h) + 0.5 * (f == h)))


def cohen_d(healthy: np.ndarray, faulty: np.ndarray) -> float:
    """(mean_f − mean_h) / pooled standard deviation."""
    nh, nf = healthy.size, faulty.size
    pooled = math.sqrt(
        ((nh - 1) * healthy.var(ddof=1) + (nf - 1) * faulty.var(ddof=1)) / (nh + nf - 2)
    )
    return float((faulty.mean() - healthy.mean()) / pooled) if pooled > 0 else float("inf")


def real_rows(path: Path, args: argparse.Namespace) -> tuple[list[dict[str, float]], float]:
    from gearfault.features.pipeline import RevolutionSource, window_features
    from gearfault.features.signals import read_recording
    from gearfault.features.speed import estimate_period

    rec = read_recording(path, list(args.channels))
    period = estimate_period(rec.channel(args.channels[0]), min_period=320).period
    kind = "mesh-phase" if args.track_mesh_phase else "period"
    rows = window_features(
        rec.data,
        RevolutionSource(kind, period=period),
        teeth=args.teeth,
        window_revolutions=args.window_revs,
        channels=rec.channels,
        sideband_spacing=args.spacing,
    )
    return rows, period


def real_study(args: argparse.Namespace) -> None:
    if not (DATA / "h30hz0.csv.gz").exists():
        print(f"real recordings not found under {DATA}; skipped")
        return
    names = [*INDICATOR_NAMES, *EXTRA]
    t0 = time.perf_counter()
    results: dict[int, dict[str, tuple[float, float]]] = {}
    periods = {}
    for load in LOADS:
        h_rows, ph = real_rows(DATA / f"h30hz{load}.csv.gz", args)
        b_rows, pb = real_rows(DATA / f"b30hz{load}.csv.gz", args)
        periods[load] = (ph, pb, len(h_rows), len(b_rows))
        results[load] = {}
        for ch in args.channels:
            for name in names:
                key = f"{ch}.{name}"
                h = np.array([r[key] for r in h_rows])
                b = np.array([r[key] for r in b_rows])
                ok = np.isfinite(h).all() and np.isfinite(b).all()
                results[load][key] = (auc(h, b), cohen_d(h, b)) if ok else (math.nan, math.nan)
    elapsed = time.perf_counter() - t0
    print(
        f"\n### Real recordings: {args.window_revs} periods per window, mesh order "
        f"{args.teeth}, sideband spacing {args.spacing} ({elapsed:.1f} s)\n"
    )
    print("| load % | period h / b [samples] | windows h / b |")
    print("|---|---|---|")
    for load, (ph, pb, nh, nb) in periods.items():
        print(f"| {load} | {ph:.2f} / {pb:.2f} | {nh} / {nb} |")
    for ch in args.channels:
        print(f"\n#### channel {ch}: AUC (P[broken > healthy]) / Cohen's d per load\n")
        print("| indicator | " + " | ".join(f"{load} %" for load in LOADS) + " | min sep. |")
        print("|---|" + "---|" * (len(LOADS) + 1))
        for name in names:
            key = f"{ch}.{name}"
            cells, seps = [], []
            for load in LOADS:
                a, d = results[load][key]
                cells.append(f"{a:.2f} / {d:+.1f}")
                seps.append(abs(a - 0.5) * 2)
            print(f"| {name} | " + " | ".join(cells) + f" | {min(seps):.2f} |")
    print(
        "\n'min sep.' = min over loads of |2·AUC − 1| (1: every window of every load on the "
        "right side, 0: no separation at some load)."
    )


# --------------------------------------------------------------------------------------------
# simulated responses
# --------------------------------------------------------------------------------------------
def sim_study(args: argparse.Namespace) -> None:
    from gearfault.features.pipeline import RevolutionSource, window_features
    from gearfault.features.response import response_signal
    from gearfault.params import Crack, IntegrationOptions, Operating, paper_pair, rpm_to_rad_per_s
    from gearfault.simulator.dynamics.simulate import simulate
    from gearfault.simulator.mesh.stiffness import mesh_stiffness

    pair = paper_pair()
    regimes = {
        "6000 r/min, b = 1e-5 m, ζ_m = 0.05 (no contact loss)": Operating(
            speed=rpm_to_rad_per_s(6000), backlash=1e-5, mesh_damping_ratio=0.05
        ),
        "10000 r/min, b = 1e-5 m, ζ_m = 0.10 (contact loss)": Operating(
            speed=rpm_to_rad_per_s(10000), backlash=1e-5, mesh_damping_ratio=0.10
        ),
    }
    depths = (0.0, 0.5e-3, 1e-3, 2e-3, 3e-3)
    opts = IntegrationOptions(
        steps_per_mesh_period=64,
        transient_revolutions=100,
        record_revolutions=args.sim_revs,
        keep_every=2,
    )
    names = list(INDICATOR_NAMES)
    for label, op in regimes.items():
        for quantity, deriv in (("y1", 2), ("x", 0)):
            t0 = time.perf_counter()
            per_depth: dict[float, list[dict[str, float]]] = {}
            clean: dict[float, dict[str, float]] = {}
            noise_sd = None
            for i, q in enumerate(depths):
                crack = Crack(depth=q) if q > 0 else None
                resp = simulate(pair, op, mesh_stiffness(pair, crack), opts, crack=crack)
                sig, fs, f_r, start = response_signal(resp, quantity, deriv)
                if noise_sd is None:
                    noise_sd = args.noise * float(np.std(sig))
                src = RevolutionSource("speed", shaft_frequency=f_r, start=start)
                rows0 = window_features(
                    sig, src, teeth=21, fs=fs, window_revolutions=args.window_revs
                )
                clean[q] = rows0[0]
                rng = np.random.default_rng(1000 + i)
                noisy = sig + noise_sd * rng.standard_normal(sig.size)
                per_depth[q] = window_features(
                    noisy, src, teeth=21, fs=fs, window_revolutions=args.window_revs
                )
            elapsed = time.perf_counter() - t0
            what = "pinion bearing acceleration ÿ₁" if deriv == 2 else "transmission error x"
            print(f"\n### Simulated: {label}; {what} ({elapsed:.1f} s)\n")
            print(
                f"Noise σ = {args.noise:g} × healthy RMS; {len(per_depth[0.0])} windows of "
                f"{args.window_revs} revolutions per depth.  Cells: Cohen's d vs healthy "
                "(noise-free value in brackets)\n"
            )
            print(
                "| indicator | q = 0 | " + " | ".join(f"{q * 1e3:g} mm" for q in depths[1:]) + " |"
            )
            print("|---|" + "---|" * len(depths))
            for name in names:
                key = f"0.{name}"
                h = np.array([r[key] for r in per_depth[0.0]])
                cells = [f"({clean[0.0][key]:.4g})"]
                for q in depths[1:]:
                    f = np.array([r[key] for r in per_depth[q]])
                    cells.append(f"{cohen_d(h, f):+.1f} ({clean[q][key]:.4g})")
                print(f"| {name} | " + " | ".join(cells) + " |")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--real", action="store_true", help="run the real-recording study")
    ap.add_argument("--sim", action="store_true", help="run the simulated study")
    ap.add_argument("--window-revs", type=int, default=4)
    ap.add_argument(
        "--track-mesh-phase",
        action="store_true",
        help="revolutions tracked through the mesh tone's phase around the estimated period (real)",
    )
    ap.add_argument("--teeth", type=int, default=160, help="mesh order per period (real)")
    ap.add_argument("--spacing", type=int, default=5, help="sideband spacing [orders] (real)")
    ap.add_argument("--channels", nargs="+", default=["a1", "a2", "a3", "a4"])
    ap.add_argument("--noise", type=float, default=0.1, help="measurement noise / RMS (sim)")
    ap.add_argument("--sim-revs", type=int, default=40, help="recorded revolutions (sim)")
    args = ap.parse_args()
    if not (args.real or args.sim):
        ap.error("choose --real and/or --sim")
    if args.real:
        real_study(args)
    if args.sim:
        sim_study(args)


if __name__ == "__main__":
    main()
