"""Poincaré sections: tooth bookkeeping, revolution strobe, interpolated strobes, tables, plots."""

from __future__ import annotations

import math
import re

import matplotlib
import numpy as np
import pytest

from gearfault.simulator import reference_systems as rs
from gearfault.simulator.flows import strobe_flow
from gearfault.simulator.motion import detect_period
from gearfault.simulator.sections import (
    phase_portrait,
    plot_phase_portrait,
    plot_section,
    poincare_section,
    revolution_section,
    strobe_time_series,
)

matplotlib.use("Agg")

TEETH = 21
NAMES = ("y_pinion", "z_pinion", "v_y_pinion", "v_z_pinion")


def _gear_like_strobes(n_revolutions: int = 10) -> np.ndarray:
    """Mesh strobes of a steady cracked run: one point per tooth, repeating every revolution."""
    rng = np.random.default_rng(0)
    per_tooth = rng.standard_normal((TEETH, 4)) * [1e-6, 1e-7, 1e-2, 1e-3]
    per_tooth[5] *= 3.0  # the cracked tooth sits far out
    return np.tile(per_tooth, (n_revolutions, 1))


def test_mesh_section_tooth_index_and_names() -> None:
    states = _gear_like_strobes()
    section = poincare_section(
        states,
        coordinates=("y_pinion", "v_y_pinion"),
        state_names=NAMES,
        units=("m", "m/s"),
        teeth=TEETH,
        first_strobe_index=3,
        period=1 / 3500,
    )
    assert len(section) == states.shape[0]
    np.testing.assert_array_equal(section.strobe_index, 3 + np.arange(states.shape[0]))
    np.testing.assert_array_equal(section.tooth_index, (3 + np.arange(states.shape[0])) % TEETH)
    np.testing.assert_array_equal(section.points, states[:, [0, 2]])
    assert section.names == ("y_pinion", "v_y_pinion") and section.units == ("m", "m/s")
    with pytest.raises(ValueError):
        section.points[0, 0] = 1.0  # read-only


def test_mesh_strobe_is_period_21_and_revolution_strobe_period_1() -> None:
    section = poincare_section(_gear_like_strobes(), units=("m", "m"), teeth=TEETH, period=1 / 3500)
    assert detect_period(section.points).period == TEETH
    rev = revolution_section(section, tooth=5)
    assert rev.strobe == "revolution" and len(rev) == 10
    assert rev.period == pytest.approx(TEETH / 3500)
    np.testing.assert_array_equal(rev.strobe_index, np.arange(10))
    assert np.all(rev.tooth_index == 5)
    assert np.ptp(rev.points, axis=0).max() == 0.0  # one point per revolution
    assert detect_period(rev.points).period == 1
    assert section.for_tooth(5).points.tolist() == rev.points.tolist()


def test_revolution_strobe_direct() -> None:
    section = poincare_section(
        _gear_like_strobes(2)[::TEETH],
        units=("m", "m"),
        strobe="revolution",
        teeth=TEETH,
        revolution_tooth=4,
    )
    assert np.all(section.tooth_index == 4)
    with pytest.raises(ValueError, match="mesh-strobe"):
        revolution_section(section)


def test_frame_for_datasets() -> None:
    section = poincare_section(
        _gear_like_strobes(2),
        coordinates=(0, 2),
        state_names=NAMES,
        units=("m", "m/s"),
        teeth=TEETH,
    )
    frame = section.to_frame()
    assert list(frame.columns) == ["strobe_index", "tooth_index", "y_pinion", "v_y_pinion"]
    assert frame.attrs["units"] == {"y_pinion": "m", "v_y_pinion": "m/s"}
    assert frame["tooth_index"].max() == TEETH - 1
    arrays = section.as_arrays()
    assert arrays["points"].shape == (2 * TEETH, 2)
    arrays["points"][0, 0] = 0.0  # copies, writable


def test_interpolated_strobes_match_exact_strobes() -> None:
    # Duffing period-1: a dense history strobed by cubic interpolation at the forcing period
    # equals the integrator's own strobes (independent sampling paths)
    omega = 1.2
    period = 2 * math.pi / omega
    p = [0.3, -1.0, 1.0, 0.2, omega]
    dense = strobe_flow(
        rs.duffing,
        [1.0, 0.0],
        p,
        period=period / 50,
        steps_per_period=4,
        transient_periods=0,
        record_periods=50 * 20,
    )
    exact = strobe_flow(
        rs.duffing,
        [1.0, 0.0],
        p,
        period=period,
        steps_per_period=200,
        transient_periods=0,
        record_periods=20,
    )
    time = (1 + np.arange(dense.strobes.shape[0])) * period / 50
    instants, states = strobe_time_series(time, dense.strobes, period, phase=0.0)
    np.testing.assert_allclose(instants, period * np.arange(1, 21), rtol=1e-12)
    np.testing.assert_allclose(states, exact.strobes, atol=1e-6)


def test_strobe_time_series_of_a_sine() -> None:
    t = np.linspace(0.0, 1.0, 2001)
    x = np.sin(2 * np.pi * 7.0 * t)
    instants, values = strobe_time_series(t, x, 1 / 7.0, phase=1 / 28.0)  # crests
    np.testing.assert_allclose(values[:, 0], 1.0, atol=1e-8)
    assert instants.size == 7
    with pytest.raises(ValueError, match="increasing"):
        strobe_time_series(t[::-1], x, 0.1)


def test_phase_portrait_drops_transient() -> None:
    t = np.linspace(0, 10, 101)
    states = np.column_stack([np.cos(t), -np.sin(t)])
    portrait = phase_portrait(states, time=t, t_start=5.0, units=("m", "m/s"))
    assert portrait.x.size == 51
    np.testing.assert_allclose(portrait.x**2 + portrait.y**2, 1.0)
    with pytest.raises(ValueError, match="needs time"):
        phase_portrait(states, t_start=1.0, units=("m", "m/s"))


def test_plots_carry_units() -> None:
    import matplotlib.pyplot as plt

    section = poincare_section(
        _gear_like_strobes(2),
        coordinates=(0, 2),
        state_names=NAMES,
        units=("m", "m/s"),
        teeth=TEETH,
    )
    ax = plot_section(section, by_tooth=True)
    assert ax.get_xlabel() == "y_pinion [m]" and ax.get_ylabel() == "v_y_pinion [m/s]"
    ax2 = plot_phase_portrait(phase_portrait(_gear_like_strobes(1), units=("m", "m")))
    assert ax2.get_xlabel() == "x0 [m]"
    plt.close("all")


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        (
            dict(coordinates=("q", 0), state_names=NAMES),
            "coordinate 'q' is not a state name; names are ('y_pinion', 'z_pinion', "
            "'v_y_pinion', 'v_z_pinion')",
        ),
        (dict(coordinates=(0, 9)), "coordinate = 9 is out of range; allowed [0, 3]"),
        (
            dict(strobe="tooth"),
            "strobe = 'tooth' is not allowed; choose 'mesh', 'revolution' or 'custom'",
        ),
        (dict(teeth=0), "teeth = 0 is out of range; allowed [1, inf)"),
        (
            dict(strobe="revolution", teeth=21, revolution_tooth=21),
            "revolution_tooth = 21 is out of range; allowed [0, 20]",
        ),
        (
            dict(state_names=("a", "b")),
            "state_names = ('a', 'b') has 2 names; allowed exactly 4, one per state coordinate",
        ),
        (dict(period=-1.0), "period = -1 s is out of range; allowed (0, inf) s"),
    ],
)
def test_bad_section_arguments(kwargs: dict[str, object], message: str) -> None:
    with pytest.raises(ValueError, match=re.escape(message)):
        poincare_section(_gear_like_strobes(1), **kwargs)  # type: ignore[arg-type]


def test_units_follow_the_chosen_coordinates_of_the_gear_state() -> None:
    """The default units were ("m", "m/s") whatever was chosen: y₁ against z₁ of the model's
    10-column state was labelled "x1 [m/s]", ``("v_y1", "y1")`` "v_y1 [m]", "y1 [m/s]"."""
    import matplotlib.pyplot as plt

    from gearfault.simulator.dynamics.model import STATE_NAMES

    rng = np.random.default_rng(3)
    states = rng.standard_normal((42, 10)) * np.r_[np.full(5, 1e-6), np.full(5, 1e-2)]
    default = poincare_section(states)
    assert default.names == ("y1", "z1") and default.units == ("m", "m")
    swapped = poincare_section(states, coordinates=("v_y1", "y1"))
    assert swapped.units == ("m/s", "m")
    np.testing.assert_array_equal(swapped.points, states[:, [5, 0]])
    portrait = phase_portrait(states, coordinates=(4, 9), state_names=STATE_NAMES)
    assert (portrait.names, portrait.units) == (("x", "v_x"), ("m", "m/s"))
    ax = plot_section(default)
    assert (ax.get_xlabel(), ax.get_ylabel()) == ("y1 [m]", "z1 [m]")
    plt.close("all")
    with pytest.raises(ValueError, match=r"units: give the units of 'x0' and 'x1'"):
        poincare_section(states[:, :4])
    with pytest.raises(ValueError, match=r"units = \('m',\): give two"):
        poincare_section(states, units=("m",))  # type: ignore[arg-type]
