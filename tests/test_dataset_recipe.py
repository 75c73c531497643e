"""Dataset recipes: strict parsing, designs (grid, Sobol', LHS), the plan and its chunks."""

from __future__ import annotations

import copy
import math
import re
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from scipy.stats import qmc

from gearfault.simulator.recipe import load_recipe, recipe_from_dict, recipe_to_dict

BASE: dict[str, Any] = {
    "name": "t",
    "seed": 3,
    "design": {
        "method": "sobol",
        "points": 64,
        "cracks_per_point": 2,
        "chunk_runs": 10,
        "operating": {
            "speed": {"min": 900.0, "max": 1100.0},
            "backlash": {"min": 0.0, "max": 5e-5},
            "error_amplitude": [1e-5, 2e-5, 3e-5, 4e-5],
            "mesh_damping_ratio": {"min": 0.02, "max": 0.1, "scale": "log"},
        },
        "crack": {"depth": {"min": 5e-4, "max": 4e-3}},
    },
}


def recipe(**changes: Any) -> Any:
    data = copy.deepcopy(BASE)
    for path, value in changes.items():
        node = data
        keys = path.split("__")
        for k in keys[:-1]:
            node = node.setdefault(k, {})
        if value is None:
            node.pop(keys[-1], None)
        else:
            node[keys[-1]] = value
    return recipe_from_dict(data)


# ---------------------------------------------------------------------------------------------
# strictness
# ---------------------------------------------------------------------------------------------
def _lit(*parts: str) -> str:
    """A pattern matching the literal ``parts`` in order (anything between them)."""
    return ".*".join(re.escape(p) for p in parts)


@pytest.mark.parametrize(
    ("change", "message"),
    [
        (
            {"colour": "red"},
            _lit("recipe [top level]: unknown key(s) ['colour']; allowed keys are [", "'seed'"),
        ),
        (
            {"design__pionts": 4},
            _lit("recipe [design]: unknown key(s) ['pionts']; allowed keys are [", "'points'"),
        ),
        (
            {"design__operating__sped": 1.0},
            _lit("[design.operating]: unknown key(s) ['sped']; allowed keys are [", "'speed'"),
        ),
        (
            {"design__operating__backlash": "1e-5"},
            _lit(
                "recipe [design.operating].backlash = '1e-5' has the wrong type (str); expected "
                "a number, a list of levels or a table {min, max, scale, count}"
            ),
        ),
        (
            {"design__operating__backlash": {"min": 0.0}},
            _lit("[design.operating].backlash: a range needs both min and max (missing max)"),
        ),
        (
            {"design__operating__backlash": {"min": 2e-5, "max": 1e-5}},
            _lit("[design.operating].backlash: min = 2e-05 must not exceed max = 1e-05"),
        ),
        (
            {"design__operating__speed": {"min": 0.0, "max": 1.0, "scale": "log"}},
            _lit("[design.operating].speed: scale = 'log' needs min > 0, got 0"),
        ),
        (
            {"design__operating__mesh_damping_ratio": 1.5},
            _lit(
                "[design.operating].mesh_damping_ratio: Operating.mesh_damping_ratio = 1.5 is out "
                "of range; allowed [0, 1)"
            ),
        ),
        (
            {"design__points": 48},
            _lit(
                "recipe [design].points = 48 must be a power of 2 for method = 'sobol'",
                "use method = 'lhs' for other counts",
            ),
        ),
        (
            {"design__points": 4.0},
            _lit(
                "recipe [design].points = 4.0 has the wrong type (float); expected a whole number"
            ),
        ),
        (
            {"design__method": "random"},
            _lit(
                "recipe [design].method = 'random' is not allowed; choose one of "
                "('grid', 'sobol', 'lhs')"
            ),
        ),
        (
            {"design__crack__depth": 0.0},
            _lit("recipe [design.crack].depth = 0 m is out of range; cracked runs need depth > 0"),
        ),
        (
            {"design__crack__depth": 9e-3},
            _lit(
                "recipe [design.crack].depth: Crack.depth = 0.009 m is out of range",
                "allowed [0, 0.00456118) m at that angle",
            ),
        ),
        (
            {"design__crack__angle": "20deg"},
            _lit(
                "recipe [design.crack].angle = '20deg' has the wrong type (str); expected a number"
            ),
        ),
        (
            {"sensor": {"quantity": "jerk"}},
            _lit(
                "recipe [sensor].quantity = 'jerk' is not allowed; choose one of "
                "('displacement', 'velocity', 'acceleration')"
            ),
        ),
        (
            {"sensor": {"samples_per_mesh_period": 48}},
            _lit(
                "recipe [sensor].samples_per_mesh_period = 48 must be ≥ 2 and divide "
                "[integration].steps_per_mesh_period = 128"
            ),
        ),
        (
            {"sensor": {"snr_db": "loud"}},
            _lit("recipe [sensor].snr_db = 'loud' has the wrong type (str); expected a number"),
        ),
        (
            {"sensor": {"noisy": True}},
            _lit("recipe [sensor]: unknown key(s) ['noisy']; allowed keys are [", "'snr_db'"),
        ),
        (
            {"record": {"spectrum_max_mesh_harmonic": 3.0}},
            _lit(
                "recipe [record].spectrum_max_mesh_harmonic = 3 is out of range; allowed "
                "[4, Nyquist] (the spectrum must reach 4 f_m)"
            ),
        ),
        (
            {"record": {"spectrum_revolutions": 500}},
            _lit(
                "recipe [record].spectrum_revolutions = 500 is out of range; allowed [1, 50] "
                "([integration].record_revolutions)"
            ),
        ),
        (
            {"record": {"features": 1}},
            _lit("recipe [record].features = 1 has the wrong type (int); expected true or false"),
        ),
        (
            {"labels": {"fault_floor": -1.0}},
            _lit("recipe [labels]: fault_floor = -1.0 is out of range; allowed (0, 1]"),
        ),
        (
            {"labels": {"floor": 1.0}},
            _lit("recipe [labels]: unknown key(s) ['floor']; allowed keys are [", "'fault_floor'"),
        ),
        (
            {"sections": {"coordinates": ["y1"]}},
            _lit("recipe [sections].coordinates = ['y1'] must list exactly two state names"),
        ),
        (
            {"sections": {"coordinates": ["y1", "w"]}},
            _lit(
                "recipe [sections].coordinates[1] = 'w' is not allowed; choose one of "
                "('y1', 'z1', 'y2', 'z2', 'x', 'v_y1', 'v_z1', 'v_y2', 'v_z2', 'v_x')"
            ),
        ),
        (
            {"integration": {"steps_per_mesh_period": "many"}},
            _lit(
                "config [integration].steps_per_mesh_period = 'many' has the wrong type (str); "
                "expected a whole number"
            ),
        ),
        (
            {"mesh": {"slice": 3}},
            _lit("config [mesh]: unknown key(s) ['slice']; allowed keys are [", "'slices'"),
        ),
        (
            {"analysis": {"lyapunov": "sometimes"}},
            _lit(
                "recipe [analysis].lyapunov = 'sometimes' is not allowed; choose true, false or "
                "'auto'"
            ),
        ),
        (
            {"analysis": {"lyapunov": False, "zero_one": False}},
            _lit(
                "recipe [analysis].lyapunov = false leaves the 0–1 test to decide chaos; it needs "
                "zero_one = true or 'auto'"
            ),
        ),
        ({"seed": -1}, _lit("recipe seed = -1 is out of range; allowed [0, 9223372036854775807]")),
        ({"seed": None}, _lit("recipe: the recipe needs seed")),
    ],
)
def test_bad_recipes_are_refused_naming_the_key(change: dict[str, Any], message: str) -> None:
    with pytest.raises(ValueError, match=message):
        recipe(**change)


def test_grid_refuses_random_design_keys() -> None:
    with pytest.raises(ValueError, match="points"):
        recipe(design__method="grid", design__cracks_per_point=None)
    with pytest.raises(ValueError, match="cracks_per_point"):
        recipe(design__method="grid", design__points=None)


def test_load_recipe_file_errors(tmp_path: Path) -> None:
    with pytest.raises(ValueError, match="does not exist"):
        load_recipe(tmp_path / "missing.toml")
    bad = tmp_path / "bad.toml"
    bad.write_text("seed = = 3\n")
    with pytest.raises(ValueError, match="not valid TOML"):
        load_recipe(bad)
    odd = tmp_path / "odd.toml"
    odd.write_text('seed = 1\n[design]\nmethod = "grid"\n[design.operating]\nbacklesh = 1.0\n')
    with pytest.raises(ValueError, match=r"odd.toml.*backlesh"):
        load_recipe(odd)


# ---------------------------------------------------------------------------------------------
# designs
# ---------------------------------------------------------------------------------------------
def test_grid_is_the_cartesian_product_with_twins_first() -> None:
    r = recipe_from_dict(
        {
            "seed": 1,
            "design": {
                "method": "grid",
                "chunk_runs": 7,
                "operating": {"backlash": [0.0, 1e-5, 2e-5], "mesh_damping_ratio": [0.04, 0.08]},
                "crack": {"depth": [1e-3, 3e-3], "angle": [0.3, 0.5]},
            },
        }
    )
    plan = r.plan()
    assert len(plan) == 3 * 2 * (1 + 4)
    combos = {(s.operating.backlash, s.operating.mesh_damping_ratio) for s in plan}
    assert combos == {(b, z) for b in (0.0, 1e-5, 2e-5) for z in (0.04, 0.08)}
    for g in range(6):
        runs = [s for s in plan if s.group == g]
        assert runs[0].crack is None and runs[0].twin_run_id == runs[0].run_id
        assert {(s.crack.depth, s.crack.angle) for s in runs[1:]} == {
            (d, a) for d in (1e-3, 3e-3) for a in (0.3, 0.5)
        }
        assert all(s.twin_run_id == runs[0].run_id for s in runs)
        assert len({s.chunk for s in runs}) == 1  # a group is never split
    assert [s.run_id for s in plan] == list(range(len(plan)))
    # groups of 5 with chunk_runs 7: one group per chunk
    assert max(s.chunk for s in plan) == 5


def test_range_with_count_in_a_grid() -> None:
    r = recipe_from_dict(
        {
            "seed": 1,
            "design": {
                "method": "grid",
                "operating": {"backlash": {"min": 0.0, "max": 4e-5, "count": 5}},
                "crack": {"depth": {"min": 1e-3, "max": 4e-3, "count": 2, "scale": "log"}},
            },
        }
    )
    plan = r.plan()
    assert sorted({s.operating.backlash for s in plan}) == pytest.approx(
        [0, 1e-5, 2e-5, 3e-5, 4e-5]
    )
    assert sorted({s.crack.depth for s in plan if s.crack}) == pytest.approx([1e-3, 4e-3])
    with pytest.raises(ValueError, match="count"):
        recipe_from_dict(
            {
                "seed": 1,
                "design": {"method": "grid", "operating": {"backlash": {"min": 0.0, "max": 1e-5}}},
            }
        ).plan()


def test_healthy_only_designs() -> None:
    grid = recipe_from_dict(
        {"seed": 1, "design": {"method": "grid", "operating": {"backlash": [0.0, 1e-5]}}}
    )
    assert [s.crack for s in grid.plan()] == [None, None]
    lhs = recipe(design__method="lhs", design__points=5, design__cracks_per_point=0)
    assert len(lhs.plan()) == 5 and not any(s.cracked for s in lhs.plan())


def _unit(plan: list[Any], name: str, lo: float, hi: float, log: bool = False) -> np.ndarray:
    twins = [s for s in plan if s.crack is None]
    v = np.array([getattr(s.operating, name) for s in twins])
    if log:
        return (np.log(v) - math.log(lo)) / (math.log(hi) - math.log(lo))
    return (v - lo) / (hi - lo)


def test_sobol_design_fills_the_box_better_than_random_and_is_seeded() -> None:
    r = recipe()
    plan = r.plan()
    assert len(plan) == 64 * 3
    u = np.column_stack(
        [
            _unit(plan, "speed", 900.0, 1100.0),
            _unit(plan, "backlash", 0.0, 5e-5),
            _unit(plan, "mesh_damping_ratio", 0.02, 0.1, log=True),
        ]
    )
    assert u.min() >= 0 and u.max() < 1
    # low discrepancy: well below i.i.d. uniform samples of the same size (median of 50)
    rng = np.random.default_rng(0)
    iid = np.median([qmc.discrepancy(rng.random((64, 3))) for _ in range(50)])
    assert qmc.discrepancy(u) < 0.5 * iid
    # levels: error amplitude takes its 4 levels 16 times each (Sobol' balance for 2^k points)
    levels = [s.operating.error_amplitude for s in plan if s.crack is None]
    assert sorted(set(levels)) == [1e-5, 2e-5, 3e-5, 4e-5]
    assert all(levels.count(v) == 16 for v in set(levels))
    # the same seed gives the same plan, another seed another one
    assert [s.operating for s in recipe().plan()] == [s.operating for s in plan]
    other = recipe(seed=4).plan()
    assert [s.operating for s in other] != [s.operating for s in plan]


def test_lhs_design_is_a_latin_hypercube() -> None:
    n = 37
    plan = recipe(design__method="lhs", design__points=n).plan()
    for name, lo, hi in (("speed", 900.0, 1100.0), ("backlash", 0.0, 5e-5)):
        strata = np.floor(_unit(plan, name, lo, hi) * n).astype(int)
        assert sorted(strata.tolist()) == list(range(n))  # one point in every stratum


def test_cracks_per_point_are_space_filling_and_within_range() -> None:
    plan = recipe().plan()
    depths = np.array([s.crack.depth for s in plan if s.crack is not None])
    assert depths.size == 128
    assert depths.min() >= 5e-4 and depths.max() <= 4e-3
    # each crack column of the joint scrambled Sobol' sequence of 64 points: one per 1/64 bin
    first = np.array([s.crack.depth for s in plan if s.crack is not None][0::2])
    bins = np.floor((first - 5e-4) / (3.5e-3) * 64).astype(int)
    assert sorted(bins.tolist()) == list(range(64))


def test_crack_grid_in_a_random_design() -> None:
    r = recipe(
        design__cracks_per_point=None,
        design__crack_grid=True,
        design__crack={"depth": [1e-3, 2e-3, 4e-3]},
    )
    plan = r.plan()
    assert len(plan) == 64 * 4
    for g in (0, 17, 63):
        assert [s.crack.depth for s in plan if s.group == g and s.crack] == [1e-3, 2e-3, 4e-3]
    with pytest.raises(ValueError, match="not both"):
        recipe(design__crack_grid=True)


def test_chunks_hold_whole_groups_up_to_chunk_runs() -> None:
    plan = recipe().plan()  # groups of 3, chunk_runs 10 -> 3 groups (9 runs) per chunk
    sizes = np.bincount([s.chunk for s in plan])
    assert sizes[:-1].tolist() == [9] * (len(sizes) - 1)
    assert sizes.sum() == len(plan)


def test_round_trip_through_the_normalised_dict() -> None:
    for r in (
        recipe(),
        recipe(design__method="lhs", design__points=7, sensor={"snr_db": [30.0, math.inf]}),
        recipe_from_dict(
            {"seed": 9, "design": {"method": "grid", "operating": {"backlash": [0.0, 1e-5]}}}
        ),
    ):
        again = recipe_from_dict(recipe_to_dict(r))
        assert again.sha256() == r.sha256()
        assert again.plan() == r.plan()


def test_noise_levels_are_a_design_dimension() -> None:
    r = recipe(sensor={"snr_db": {"min": 20.0, "max": 40.0}})
    plan = r.plan()
    snr = [s.noise_snr_db for s in plan]
    assert 20.0 <= min(snr) and max(snr) <= 40.0
    for g in range(64):  # a group shares its noise level
        assert len({s.noise_snr_db for s in plan if s.group == g}) == 1
    assert all(math.isinf(s.noise_snr_db) for s in recipe().plan())


def test_thresholds_and_defaults_are_in_the_normalised_recipe() -> None:
    d = recipe(labels={"fault_floor": 2e-3}).to_dict()
    assert d["labels"]["fault_floor"] == 2e-3
    assert d["labels"]["chaos_evidence"] == "lyapunov"
    assert d["sensor"]["quantity"] == "acceleration"
    assert d["integration"]["steps_per_mesh_period"] == 128


def test_recipe_parts_built_in_python_are_validated_as_the_parser_does() -> None:
    """The recipe's dataclasses took any value when built directly (only the TOML parser
    checked): quantity 'temperature', points −3, min > max, scale 'cubic', rel_tol −1 and a
    spectrum of more revolutions than the record were all accepted (a helper's audit)."""
    import dataclasses

    from gearfault.simulator.recipe import (
        AnalysisSettings,
        ParameterSpec,
        RecordSettings,
        SensorSettings,
    )

    cases = [
        (lambda: SensorSettings(quantity="temperature"), "[sensor].quantity = 'temperature'"),
        (lambda: SensorSettings(coordinate="q9"), "[sensor].coordinate = 'q9' is not allowed"),
        (lambda: ParameterSpec("speed", "range", (), 9.0, 1.0), "min = 9 must not exceed max"),
        (lambda: ParameterSpec("speed", "range", (), 1.0, 9.0, "cubic"), ".scale = 'cubic'"),
        (lambda: ParameterSpec("speed", "levels", (1.0, 1.0)), "give distinct levels"),
        (lambda: ParameterSpec("speed", "fixed", ()), "a fixed value needs exactly one"),
        (lambda: AnalysisSettings(rel_tol=-1.0), "[analysis].rel_tol = -1 is out of range"),
        (lambda: AnalysisSettings(lyapunov="yes"), "[analysis].lyapunov = 'yes'"),
        (
            lambda: AnalysisSettings(lyapunov_extension=5),
            "[analysis].lyapunov_extension = 5 is not allowed; choose 1, 4, 16, 64 or 256",
        ),
        (lambda: RecordSettings(spectrum_window="kaiser"), "spectrum_window = 'kaiser'"),
    ]
    for build, message in cases:
        with pytest.raises(ValueError, match=re.escape(message)):
            build()
    recipe = recipe_from_dict(copy.deepcopy(BASE))
    with pytest.raises(ValueError, match=r"\[design\]\.points = -3 is out of range"):
        dataclasses.replace(recipe.design, points=-3)
    revs = recipe.integration.record_revolutions
    with pytest.raises(ValueError, match=r"\[record\]\.spectrum_revolutions = 999 is out of range"):
        dataclasses.replace(recipe, record=RecordSettings(spectrum_revolutions=999))
    assert dataclasses.replace(recipe, record=RecordSettings(spectrum_revolutions=revs)).record


@pytest.mark.parametrize(
    "recipe", ["reference", "heldout_operating", "heldout_depth", "heldout_noise"]
)
def test_crack_draws_are_independent_of_the_operating_point(recipe: str) -> None:
    from scipy.stats import spearmanr

    root = Path(__file__).resolve().parents[1]
    plan = load_recipe(root / "datasets" / f"{recipe}.toml").plan()
    cracked = [r for r in plan if r.crack is not None]
    depth = [r.crack.depth for r in cracked]  # type: ignore[union-attr]
    for name in ("speed", "backlash", "error_amplitude", "input_torque"):
        values = [getattr(r.operating, name) for r in cracked]
        if len(set(values)) > 1:
            rho = spearmanr(values, depth).statistic
            # plan scheme 1 (cracks from a second scrambled Sobol' sequence paired index by
            # index) gave +0.79 / +0.55 / +0.59 / -0.69 against speed on these four recipes
            assert abs(rho) < 0.1, f"{recipe}: Spearman(depth, {name}) = {rho:+.2f}"


def test_cracks_and_operating_points_are_drawn_as_one_design() -> None:
    """Over ten seeds, no crack draw leans on an operating dimension or on the point's other
    crack: the correlations stay at the size of the Sobol' design's own ones (an i.i.d. draw of
    64 would give ~0.13 each), and the (speed, depth) pairs fill their square as evenly as the
    design's operating pairs fill theirs."""
    from scipy.stats import spearmanr

    def unit(runs: list[Any], name: str, lo: float, hi: float) -> np.ndarray:
        return (np.array([getattr(r.operating, name) for r in runs]) - lo) / (hi - lo)

    worst, spread = 0.0, []
    for seed in range(10):
        plan = recipe(seed=seed).plan()
        groups: dict[int, list[Any]] = {}
        for run in plan:
            if run.crack is not None:
                groups.setdefault(run.group, []).append(run)
        first = [g[0] for g in groups.values()]
        depth = np.array([r.crack.depth for r in first])
        other = [g[1].crack.depth for g in groups.values()]
        for name in ("speed", "backlash", "error_amplitude", "mesh_damping_ratio"):
            values = [getattr(r.operating, name) for r in first]
            worst = max(worst, abs(spearmanr(values, depth).statistic))
        worst = max(worst, abs(spearmanr(depth, other).statistic))
        speed_depth = np.column_stack([unit(first, "speed", 900, 1100), (depth - 5e-4) / 3.5e-3])
        speed_backlash = np.column_stack(
            [unit(first, "speed", 900, 1100), unit(first, "backlash", 0, 5e-5)]
        )
        spread.append(qmc.discrepancy(speed_depth) / qmc.discrepancy(speed_backlash))
    # plan scheme 1 (a second Sobol' sequence per crack, paired by index) reached 0.98 here
    assert worst < 0.2, worst
    assert max(spread) < 3.0, spread


def test_recipe_values_built_in_python_are_range_checked_and_big_crack_grids_allowed() -> None:
    """A helper's review: with the checks only in the parser, a recipe built in Python took a
    speed of inf or −5 rad/s, an SNR of −200 dB and a crack of −1 mm (each failing only in
    ``plan()``, or not at all); and the new cap of 1000 refused a 1001-depth crack grid."""
    import dataclasses

    from gearfault.simulator.recipe import NOISE_DIMENSION, ParameterSpec

    recipe = recipe_from_dict(copy.deepcopy(BASE))
    design = recipe.design

    def with_operating(name: str, spec: ParameterSpec) -> object:
        return dataclasses.replace(
            recipe, design=dataclasses.replace(design, operating={**design.operating, name: spec})
        )

    with pytest.raises(ValueError, match=r"recipe \[design\] speed = inf must be a finite"):
        with_operating("speed", ParameterSpec("speed", "fixed", (math.inf,)))
    with pytest.raises(ValueError, match=r"\[design.operating\].speed: Operating.speed = -5"):
        with_operating("speed", ParameterSpec("speed", "range", (), -5.0, 10.0))
    with pytest.raises(ValueError, match=r"snr_db = -200 dB is out of range"):
        with_operating(
            NOISE_DIMENSION, ParameterSpec(NOISE_DIMENSION, "levels", (math.inf, -200.0))
        )
    depth = ParameterSpec("depth", "levels", (-1e-3, 1e-3))
    with pytest.raises(ValueError, match=r"\[design.crack\].depth = -0.001 m is out of range"):
        dataclasses.replace(
            recipe, design=dataclasses.replace(design, crack={**design.crack, "depth": depth})
        )
    grid = copy.deepcopy(BASE)
    grid["design"] = {
        "method": "grid",
        "operating": {"speed": 1000.0},
        "crack": {"depth": {"min": 1e-4, "max": 2e-3, "count": 1001}},
    }
    assert recipe_from_dict(grid).design.cracks_per_point == 1001
