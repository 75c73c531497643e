"""Real recordings: nested leave-one-load-out (configuration chosen on the training loads only).

``python benchmarks/bench_realdata.py``
    Window features of the 10 SpectraQuest recordings, then the nested study
    (:mod:`gearfault.diagnosis.nested`) with the candidate list restricted to all / level-free
    / level feature sets × both methods / DBSCAN only / HDBSCAN only; the chosen configuration
    per outer load; the plain leave-one-load-out table of every fixed candidate (outer scores,
    for reference only — picking its best row is selection on the test loads); timings.
    Markdown tables (copied into docs/notes/realdata.md).
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
RECORDINGS = ROOT.parent / "shared" / "data" / "spectraquest-gfd"


def _fmt(values: list[float] | tuple[float, ...]) -> str:
    return " / ".join(f"{v:.3f}" for v in values)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--data", type=Path, default=RECORDINGS)
    parser.add_argument(
        "--revolution-source",
        choices=("estimate", "mesh-phase"),
        default="estimate",
        help="revolutions from a constant estimated period (default) or tracked through the "
        "mesh tone's phase (tacholess order tracking)",
    )
    args = parser.parse_args()
    if not (args.data / "h30hz0.csv.gz").exists():
        print(f"recordings not found under {args.data}; skipped")
        return 0

    from gearfault.diagnosis import nested as N
    from gearfault.diagnosis.realdata import find_recordings, recording_windows

    t0 = time.perf_counter()
    windows = {
        load: {
            kind: recording_windows(p, {"revolution_source": args.revolution_source})
            for kind, p in pair.items()
        }
        for load, pair in find_recordings(args.data).items()
    }
    t_windows = time.perf_counter() - t0
    loads = sorted(windows)
    counts = ", ".join(
        f"{k}: {len(windows[k]['healthy'])}/{len(windows[k]['broken'])}" for k in loads
    )
    print(
        f"window features of {2 * len(loads)} recordings ({args.revolution_source}): "
        f"{t_windows:.2f} s"
    )
    print(f"windows per load (healthy/broken): {counts}")

    cache: N.Cache = {}
    everything = N.default_candidates()
    t0 = time.perf_counter()
    full = N.nested_leave_one_load_out(windows, everything, cache=cache)
    t_nested = time.perf_counter() - t0

    variants = []
    for level_name, level in (("all", None), ("level-free", False), ("level only", True)):
        for method_name, methods in (
            ("both", N.METHODS),
            ("DBSCAN", ("dbscan",)),
            ("HDBSCAN", ("hdbscan",)),
        ):
            cands = N.default_candidates(level=level, methods=methods)
            t1 = time.perf_counter()
            res = N.nested_leave_one_load_out(windows, cands, cache=cache)
            variants.append((level_name, method_name, len(cands), res, time.perf_counter() - t1))

    t0 = time.perf_counter()
    table = N.candidate_table(windows, everything)  # no cache: a fair baseline timing
    t_table = time.perf_counter() - t0
    outer_ba = {(sc.candidate, r.load): r.balanced_accuracy for sc in table for r in sc.results}
    head = " / ".join(f"{k} %" for k in loads)
    print("\n## Nested leave-one-load-out (selection on training loads only)\n")
    print(f"| feature sets | methods | candidates | outer balanced accuracy {head} | min | mean |")
    print("|---|---|---|---|---|---|")
    for level_name, method_name, n, res, _ in variants:
        print(
            f"| {level_name} | {method_name} | {n} | {_fmt(res.balanced_accuracies)} | "
            f"{res.min_balanced_accuracy:.3f} | {res.mean_balanced_accuracy:.3f} |"
        )

    for level_name, method_name, _, res, _ in variants:
        if method_name != "both":
            continue
        print(f"\n### Chosen per outer load — {level_name} feature sets, both methods\n")
        print(
            "| outer load | chosen (features / method / target) | inner worst | inner mean | "
            "tied | healthy recall | broken recall | balanced accuracy | recording labels h / b | "
            "outer BA of the tied candidates |"
        )
        print("|---|---|---|---|---|---|---|---|---|---|")
        for r in res.outer:
            o = r.outer
            tied = [outer_ba[(x.candidate, r.load)] for x in r.ranking if x.key == r.chosen.key]
            print(
                f"| {r.load} % | {r.candidate.name} | {r.inner_worst:.3f} | {r.inner_mean:.3f} | "
                f"{r.tied} | {o.healthy_recall:.3f} ({o.healthy_windows}) | "
                f"{o.broken_recall:.3f} ({o.broken_windows}) | {o.balanced_accuracy:.3f} | "
                f"{o.healthy_section} / {o.broken_section} | "
                f"{min(tied):.3f}–{max(tied):.3f} |"
            )

    print("\n### Inner balanced accuracy of the chosen candidate, per inner load\n")
    print("| outer load | chosen | inner loads | inner balanced accuracy |")
    print("|---|---|---|---|")
    for r in full.outer:
        print(
            f"| {r.load} % | {r.candidate.name} | {' / '.join(map(str, r.training_loads))} | "
            f"{_fmt([x.balanced_accuracy for x in r.chosen.results])} |"
        )

    print(
        "\n## Plain leave-one-load-out of every fixed candidate (outer scores; NOT a selection)\n"
    )
    print(
        f"| features | level | method | target | balanced accuracy {head} | min | mean | "
        "broken recordings called faulty | hdbscan no-cluster warnings |"
    )
    print("|---|---|---|---|---|---|---|---|---|")
    for s in table:
        c = s.candidate
        if s.error:
            print(
                f"| {c.features.name} | {c.features.level} | {c.method} | "
                f"{c.false_alarm_rate:g} | failed: {s.error} | | | | |"
            )
            continue
        faulty = sum(r.broken_section == "faulty" for r in s.results)
        print(
            f"| {c.features.name} | {'yes' if c.features.level else 'no'} | "
            f"{c.method.upper()} | {c.false_alarm_rate:g} | "
            f"{_fmt([r.balanced_accuracy for r in s.results])} | {s.worst:.3f} | {s.mean:.3f} | "
            f"{faulty}/{len(s.results)} | {s.no_cluster_warnings} |"
        )
    ok = [s for s in table if not s.error]
    best = max(ok, key=lambda s: s.key)
    print(
        f"\nbest fixed candidate chosen on the OUTER table (optimistic): {best.candidate.name}: "
        f"min {best.worst:.3f}, mean {best.mean:.3f}; candidates with min ≥ 0.9: "
        f"{sum(s.worst >= 0.9 for s in ok)}/{len(ok)} "
        f"(level-free: {sum(s.worst >= 0.9 for s in ok if not s.candidate.features.level)})"
    )

    inner = {k: v for k, v in cache.items() if len(k[1]) == len(loads) - 1}
    hd_inner = [v for k, v in inner.items() if k[0].method == "hdbscan"]
    print(
        f"\ninner studies (candidate × outer load): {len(inner)}; failed fits: "
        f"{sum(bool(v[1]) for v in inner.values())}; hdbscan no-cluster warnings: "
        f"{sum(v[2] for v in hd_inner)} (in {sum(v[2] > 0 for v in hd_inner)} of "
        f"{len(hd_inner)} HDBSCAN inner studies)"
    )
    print("\n## Timings\n")
    print("| step | time |")
    print("|---|---|")
    print(f"| window features, {2 * len(loads)} recordings | {t_windows:.2f} s |")
    n_fits = len(everything) * len(loads) * (len(loads) - 1)
    print(
        f"| nested study, {len(everything)} candidates, cold ({n_fits} inner fits + refits) | "
        f"{t_nested:.2f} s ({1e3 * t_nested / n_fits:.1f} ms per inner fit) |"
    )
    for level_name, method_name, n, _, dt in variants:
        print(f"| nested, {level_name} / {method_name} ({n} candidates), cached | {dt:.3f} s |")
    print(
        f"| plain leave-one-load-out of every candidate (baseline, not nested) | {t_table:.2f} s |"
    )
    print(f"| ratio nested (cold) / plain table (same run) | {t_nested / t_table:.2f} |")
    print(f"| ratio nested (cold) / window features | {t_nested / t_windows:.1f} |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
