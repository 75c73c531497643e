"""Benchmark of the dynamic simulator: the compiled RK4 path against the solve_ivp path.

Run: ``python benchmarks/bench_dynamics.py [--quick]``.  Prints, from one run on this machine:

* fast path: RK4 steps/s and mesh periods/s (single thread = per core), over a long run;
* tangent (variational) kernel: steps/s with one tangent vector;
* reference path (``solve_ivp`` DOP853, Python right-hand side, best of the same number of
  repeats as the fast path): mesh periods/s at rtol 1e-10, 1e-6, 1e-7, 1e-8, and the speed
  ratio at the fast path's accuracy on the same model, interpolated between the two
  tolerances that bracket it (target ≥ 1000×);
* compile overhead: a fresh process with an empty numba cache, then a second process with the
  cache filled (the cached overhead).

The model is the paper's pair with the potential-energy stiffness table when available (a
synthetic one otherwise) at 10 000 r/min in a regular regime without contact loss
(er₁ = 3e-6 m), N = 128 steps per mesh period.
"""

from __future__ import annotations

import argparse
import itertools
import os
import subprocess
import sys
import tempfile
import textwrap
import time

import numpy as np

from gearfault.params import IntegrationOptions, Operating, paper_pair
from gearfault.simulator.dynamics import (
    advance,
    advance_tangent,
    build_model,
    kernel_system,
    runaway_limit,
    simulate,
)
from gearfault.simulator.dynamics.synthetic import synthetic_stiffness

PAIR = paper_pair()
OP = Operating(error_amplitude=3e-6)
N = 128


def _table():
    try:
        from gearfault.simulator.mesh.stiffness import mesh_stiffness

        return mesh_stiffness(PAIR), "potential-energy model"
    except ImportError:
        return synthetic_stiffness(21, 5.9e8, 0.095), "synthetic"


def _best(fn, repeat: int) -> float:
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def bench_fast(table, revolutions: int, repeat: int) -> tuple[float, float]:
    model = build_model(PAIR, OP, table)
    system = kernel_system(model, N, runaway_limit(PAIR))
    u0 = model.static_equilibrium()
    n_mesh = 21 * revolutions
    advance(system, u0, 0, 21, store_strobes=False)  # warm (load from cache / compile)
    dt = _best(lambda: advance(system, u0, 0, n_mesh, store_strobes=False), repeat)
    steps = n_mesh * N / dt
    advance_tangent(system, u0, np.ones((1, 10)), 0, 1)  # warm
    dt_t = _best(lambda: advance_tangent(system, u0, np.ones((1, 10)), 0, n_mesh // 4), repeat)
    return steps, (n_mesh // 4) * N / dt_t


def _error(strobes, truth) -> float:
    return float(np.max(np.abs(strobes - truth) / np.abs(truth).max(axis=0)))


def bench_reference(table, rtols: list[float], repeat: int) -> dict[str, float]:
    start = simulate(
        PAIR,
        OP,
        table,
        IntegrationOptions(transient_revolutions=30, record_revolutions=1, store_series=False),
    )
    u0 = start.revolution_strobe_state[0]
    one = IntegrationOptions(
        transient_revolutions=0, record_revolutions=1, store_series=False, steps_per_mesh_period=N
    )
    truth = simulate(
        PAIR,
        OP,
        table,
        IntegrationOptions(
            transient_revolutions=0,
            record_revolutions=1,
            store_series=False,
            steps_per_mesh_period=4096,
        ),
        initial_state=u0,
    ).mesh_strobe_state
    fast = simulate(PAIR, OP, table, one, initial_state=u0).mesh_strobe_state
    out = {"fast_error": _error(fast, truth)}
    for rtol in rtols:

        def run(rtol: float = rtol):
            return simulate(
                PAIR, OP, table, one, initial_state=u0, method="reference", reference_rtol=rtol
            )

        dt = _best(run, repeat)  # best of as many repeats as the fast path gets
        out[f"ref_{rtol:g}_mesh_per_s"] = 21 / dt
        out[f"ref_{rtol:g}_error"] = _error(run().mesh_strobe_state, truth)
    return out


def same_accuracy_ratio(res: dict[str, float], fast_mesh: float, rtols: list[float]) -> str:
    """The speed ratio at the fast path's error: the two tolerances that bracket it and the
    log-log interpolation between them (the first rtol at or below the error alone would
    credit the reference with up to a decade more accuracy than the fast path has)."""
    target = res["fast_error"]
    pts = sorted(
        ((res[f"ref_{rt:g}_error"], fast_mesh / res[f"ref_{rt:g}_mesh_per_s"], rt) for rt in rtols),
        reverse=True,
    )  # from the loosest (largest error) to the tightest
    for (e_hi, q_hi, rt_hi), (e_lo, q_lo, rt_lo) in itertools.pairwise(pts):
        if e_lo <= target <= e_hi and e_lo < e_hi:
            w = (np.log(e_hi) - np.log(target)) / (np.log(e_hi) - np.log(e_lo))
            q = float(np.exp((1 - w) * np.log(q_hi) + w * np.log(q_lo)))
            return (
                f"same accuracy ({target:.2e}): fast/reference ≈ {q:,.0f}× (log-interpolated "
                f"between rtol {rt_hi:g}, error {e_hi:.2e}: {q_hi:,.0f}×, and rtol {rt_lo:g}, "
                f"error {e_lo:.2e}: {q_lo:,.0f}×)   (target ≥ 1000×)"
            )
    return f"same accuracy: no two tolerances bracket the fast path's error {target:.2e}"


_CHILD = textwrap.dedent(
    """
    import time
    t0 = time.perf_counter()
    from gearfault.params import IntegrationOptions, Operating, paper_pair
    from gearfault.simulator.dynamics import simulate
    from gearfault.simulator.dynamics.synthetic import synthetic_stiffness
    args = (paper_pair(), Operating(), synthetic_stiffness(21, 4e8, 0.05),
            IntegrationOptions(transient_revolutions=0, record_revolutions=1))
    t1 = time.perf_counter()
    simulate(*args)
    t2 = time.perf_counter()
    simulate(*args)
    t3 = time.perf_counter()
    print(f"{t1 - t0:.6f} {t2 - t1:.6f} {t3 - t2:.6f}")
    """
)


def bench_compile() -> list[tuple[float, ...]]:
    """(import, first simulate, second simulate) [s] in a fresh process, twice, same cache."""
    with tempfile.TemporaryDirectory() as cache:
        env = dict(os.environ, NUMBA_CACHE_DIR=cache)
        times = []
        for _ in range(2):
            out = subprocess.run(
                [sys.executable, "-c", _CHILD], env=env, check=True, capture_output=True, text=True
            ).stdout.split()
            times.append(tuple(float(v) for v in out))
    return times


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="shorter runs")
    args = parser.parse_args()
    table, source = _table()
    revs = 200 if args.quick else 1000
    print(f"model: paper pair, {source} stiffness, 10 000 r/min, er = 3e-6 m, N = {N}")
    steps, tangent_steps = bench_fast(table, revs, 2 if args.quick else 3)
    f_mesh = 3500.0
    print(
        f"fast RK4 (1 thread): {steps / 1e6:.2f} M steps/s = {steps / N:,.0f} mesh periods/s "
        f"= {steps / N / f_mesh:.1f}× real time   (target ≥ 10 M steps/s per core)"
    )
    print(f"tangent kernel (1 vector): {tangent_steps / 1e6:.2f} M steps/s")
    res = bench_reference(table, [1e-10, 1e-6, 1e-7, 1e-8], 2 if args.quick else 3)
    fast_mesh = steps / N
    print(f"fast path strobe error at N = {N}: {res['fast_error']:.2e} (vs N = 4096)")
    for rtol in (1e-10, 1e-6, 1e-7, 1e-8):
        r = res[f"ref_{rtol:g}_mesh_per_s"]
        print(
            f"solve_ivp DOP853 rtol {rtol:g}: {r:,.1f} mesh periods/s, strobe error "
            f"{res[f'ref_{rtol:g}_error']:.2e}; fast/reference = {fast_mesh / r:,.0f}×"
        )
    print(same_accuracy_ratio(res, fast_mesh, [1e-6, 1e-7, 1e-8, 1e-10]))
    (imp0, first0, again0), (imp1, first1, again1) = bench_compile()
    print(
        f"first process, empty numba cache: import {imp0:.2f} s, first simulate {first0:.2f} s, "
        f"second {again0 * 1e3:.1f} ms -> compile overhead {first0 - again0:.2f} s"
    )
    print(
        f"second process, cache filled:     import {imp1:.2f} s, first simulate {first1:.2f} s, "
        f"second {again1 * 1e3:.1f} ms -> cached overhead {first1 - again1:.2f} s"
    )


if __name__ == "__main__":
    main()
