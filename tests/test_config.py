"""Config files: round trip, partial sections, unknown keys and wrong types are errors."""

from __future__ import annotations

import json
import math

import pytest

from gearfault.config import dump_config, load_config, scenario_from_dict, scenario_to_dict
from gearfault.params import Crack, Operating, Scenario


@pytest.mark.parametrize("suffix", [".toml", ".json"])
def test_round_trip(tmp_path, suffix):
    s = Scenario(
        crack=Crack(depth=2e-3, angle=math.radians(30)), operating=Operating(backlash=2e-5)
    )
    path = tmp_path / f"c{suffix}"
    dump_config(s, path)
    back = load_config(path)
    assert back == s
    assert scenario_to_dict(back) == scenario_to_dict(s)


def test_partial_sections_keep_defaults(tmp_path):
    path = tmp_path / "c.toml"
    path.write_text("[operating]\nbacklash = 3e-5\n[pair.pinion]\nmass = 1.0\n")
    s = load_config(path)
    assert s.operating.backlash == 3e-5
    assert s.operating.mesh_damping_ratio == Operating().mesh_damping_ratio
    assert s.pair.pinion.mass == 1.0 and s.pair.pinion.teeth == 21
    assert s.crack is None


@pytest.mark.parametrize(
    ("data", "message"),
    [
        (
            {"operating": {"backlash": 1e-5, "speeed": 3.0}},
            "config [operating]: unknown key(s) ['speeed']; allowed keys are ['backlash', "
            "'bearing_damping_ratio', 'error_amplitude', 'error_phase', 'input_torque', "
            "'mean_error', 'mesh_damping_ratio', 'speed']",
        ),
        (
            {"operating": {"backlash": "1e-5"}},
            "config [operating].backlash = '1e-5' has the wrong type (str); expected a number",
        ),
        (
            {"pair": {"pinion": {"teeth": 21.5}}},
            "config [pair.pinion].teeth = 21.5 has the wrong type (float); expected a whole number",
        ),
        (
            {"pair": {"gear": {"hand": "up"}}},
            "config [pair.gear].hand = 'up' has the wrong type (str); expected one of "
            "('right', 'left')",
        ),
        (
            {"mesh": {"slices": True}},
            "config [mesh].slices = True has the wrong type (bool); expected a whole number",
        ),
        (
            {"mesh": {"crack_weakens_root_segment": 1}},
            "config [mesh].crack_weakens_root_segment = 1 has the wrong type (int); expected true "
            "or false",
        ),
        (
            {"bogus": {}},
            "config: unknown section(s) ['bogus']; allowed are ['crack', 'integration', 'mesh', "
            "'operating', 'pair']",
        ),
        (
            {"pair": {"wheel": {}}},
            "config [pair]: unknown key(s) ['wheel']; allowed are ['gear', 'pinion']",
        ),
        ({"crack": {"angle": 0.3}}, "config [crack]: missing required key(s) ['depth']"),
        (
            {"crack": {"depth": 0.009}},
            "config [crack].depth = 0.009 m is out of range for the pinion at crack angle 20°: "
            "the crack tip would pass the tooth centre line; allowed [0, 0.00456118) m at that "
            "angle",
        ),
    ],
)
def test_bad_configs_are_errors(data, message):
    with pytest.raises(ValueError) as info:
        scenario_from_dict(data)
    assert str(info.value) == message


def test_bad_files(tmp_path):
    with pytest.raises(ValueError, match="does not exist"):
        load_config(tmp_path / "nope.toml")
    bad = tmp_path / "x.toml"
    bad.write_text("[operating\n")
    with pytest.raises(ValueError, match="is not valid TOML"):
        load_config(bad)
    y = tmp_path / "x.yaml"
    y.write_text("a: 1")
    with pytest.raises(ValueError, match=r"unknown format '\.yaml'"):
        load_config(y)
    j = tmp_path / "x.json"
    j.write_text(json.dumps({"operating": {"backlash": 2e-5}}))
    assert load_config(j).operating.backlash == 2e-5


def test_cli_reports_a_crack_without_depth_in_one_line(tmp_path, capsys):
    from gearfault.cli import main

    path = tmp_path / "c.toml"
    path.write_text("[crack]\nangle = 0.3\n")
    out = tmp_path / "out.toml"
    assert main(["config", "--config", str(path), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "Traceback" not in err
    assert err.splitlines() == [
        f"gearfault: error: config file {str(path)!r} [crack]: missing required key(s) ['depth']"
    ]
    assert not out.exists()
