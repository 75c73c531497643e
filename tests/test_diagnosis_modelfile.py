"""Model files: JSON + npz only, verified on load; tampered or incompatible files refused."""

from __future__ import annotations

import hashlib
import io
import json
import zipfile
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from test_diagnosis_estimators import (
    AMPLITUDE,
    CENTRE,
    OMEGA,
    Z,
    circle_offsets,
    circle_section,
    crack_offsets,
    healthy_training,
    henon,
    kicked_torus,
    labelled_training,
    period3_section,
    reference_data,
    section,
    spiral_offsets,
    spiral_section,
    stack,
)

from gearfault.diagnosis.estimators import DBSCANDiagnoser, HDBSCANDiagnoser
from gearfault.diagnosis.modelfile import (
    ModelFileError,
    load_model,
    model_paths,
    save_model,
    versions_compatible,
)

CARD = {"training_data": {"points_sha256": "0" * 64}, "heldout_scores": {}}


def reseal(json_path: Path, doc: dict[str, Any]) -> None:
    """Write an edited model document with a matching content hash (as a forger would)."""
    body = {k: v for k, v in doc.items() if k != "content_sha256"}
    canonical = json.dumps(body, sort_keys=True, separators=(",", ":"), ensure_ascii=True)
    doc["content_sha256"] = hashlib.sha256(canonical.encode()).hexdigest()
    json_path.write_text(json.dumps(doc))


def load_as_written_before(json_path: Path, param: str, fitted: tuple[str, ...] = ()) -> Any:
    """The estimator of a saved model file rewritten as a file from before the option
    ``param`` (and its ``fitted`` values) existed."""
    doc = json.loads(json_path.read_text())
    del doc["params"][param]
    for key in fitted:
        del doc["fitted"][key]
    reseal(json_path, doc)
    return load_model(json_path).estimator


def fitted(cls: type, reference: str) -> tuple[object, np.ndarray, np.ndarray]:
    if reference == "section":
        X, g = healthy_training()
        est = cls(strobes_per_revolution=Z).fit(X, None, g)
        Xt, gt = stack([section(crack_offsets(0.03, 0.6)), henon(420), section()])
    else:
        X, g = reference_data()
        est = cls(reference="healthy", false_alarm_rate=0.05).fit(X, None, g)
        Xt = np.random.default_rng(1).normal(scale=0.7, size=(50, 2))
        gt = np.repeat([0, 1], 25)
    return est, Xt, gt


@pytest.mark.parametrize("cls", [DBSCANDiagnoser, HDBSCANDiagnoser])
@pytest.mark.parametrize("reference", ["section", "healthy"])
def test_round_trip_gives_identical_diagnoses(tmp_path, cls, reference):
    est, Xt, gt = fitted(cls, reference)
    json_path, npz_path = save_model(tmp_path / "m", est, input_spec={"kind": "section"}, card=CARD)
    assert json_path.name == "m.json" and npz_path.name == "m.npz"
    model = load_model(tmp_path / "m.json")
    a, b = est.diagnose(Xt, gt), model.estimator.diagnose(Xt, gt)
    assert np.array_equal(a.point_labels, b.point_labels)
    assert np.array_equal(a.section_labels, b.section_labels)
    np.testing.assert_allclose(a.point_confidence, b.point_confidence, rtol=1e-12)
    assert model.estimator.get_params() == est.get_params()
    assert model.card["training_data"]["points_sha256"] == "0" * 64
    # parameters and arrays only: the npz holds plain float arrays, no pickles
    with zipfile.ZipFile(npz_path) as zf:
        for name in zf.namelist():
            arr = np.lib.format.read_array(io.BytesIO(zf.read(name)), allow_pickle=False)
            assert arr.dtype == np.float64
    assert not list(tmp_path.glob(".*tmp*"))  # atomic writes leave no temporaries


def test_equal_models_give_equal_bytes(tmp_path):
    est, _, _ = fitted(DBSCANDiagnoser, "healthy")
    save_model(tmp_path / "a", est, input_spec={}, card=CARD)
    save_model(tmp_path / "b", est, input_spec={}, card=CARD)
    assert (tmp_path / "a.npz").read_bytes() == (tmp_path / "b.npz").read_bytes()


def test_edited_json_is_refused(tmp_path):
    est, _, _ = fitted(DBSCANDiagnoser, "section")
    json_path, _ = save_model(tmp_path / "m", est, input_spec={}, card=CARD)
    doc = json.loads(json_path.read_text())
    doc["fitted"]["eps_"] = 0.5  # a plausible tampering
    json_path.write_text(json.dumps(doc))
    with pytest.raises(ModelFileError, match="content hash mismatch"):
        load_model(json_path)


def test_edited_arrays_are_refused(tmp_path):
    est, _, _ = fitted(DBSCANDiagnoser, "healthy")
    _, npz_path = save_model(tmp_path / "m", est, input_spec={}, card=CARD)
    data = bytearray(npz_path.read_bytes())
    data[-200] ^= 0xFF
    npz_path.write_bytes(bytes(data))
    with pytest.raises(ModelFileError, match="does not match its recorded SHA-256"):
        load_model(tmp_path / "m")


def test_a_renamed_model_is_refused_naming_the_array_file_it_needs(tmp_path):
    est, _, _ = fitted(DBSCANDiagnoser, "section")
    json_path, npz_path = save_model(tmp_path / "m", est, input_spec={}, card=CARD)
    renamed = tmp_path / "renamed"
    renamed.mkdir()
    (renamed / "a.json").write_bytes(json_path.read_bytes())
    (renamed / "a.npz").write_bytes(npz_path.read_bytes())
    with pytest.raises(ModelFileError) as err:
        load_model(renamed / "a")
    assert str(err.value).endswith(
        f"array file {renamed / 'm.npz'} is missing (the model document names its array file; "
        "a renamed model needs both files renamed back, or saved again)"
    )
    (renamed / "a.npz").rename(renamed / "m.npz")  # renamed back: loads
    assert load_model(renamed / "a").estimator.get_params() == est.get_params()


def test_object_arrays_cannot_be_smuggled_in(tmp_path):
    """A rewritten npz with a pickled member and a matching (re-computed) hash still fails."""
    est, _, _ = fitted(DBSCANDiagnoser, "healthy")
    json_path, npz_path = save_model(tmp_path / "m", est, input_spec={}, card=CARD)
    buf = io.BytesIO()
    np.savez(
        buf,
        core_samples_=np.array([{"a": 1}], dtype=object),
        scale_centre_=np.zeros(2),
        scale_scale_=np.ones(2),
    )
    npz_path.write_bytes(buf.getvalue())
    doc = json.loads(json_path.read_text())
    doc["arrays_sha256"] = hashlib.sha256(buf.getvalue()).hexdigest()
    reseal(json_path, doc)
    with pytest.raises(ModelFileError, match="unreadable"):
        load_model(json_path)


def test_incompatible_versions_are_refused(tmp_path):
    est, _, _ = fitted(DBSCANDiagnoser, "section")
    json_path, _ = save_model(tmp_path / "m", est, input_spec={}, card=CARD)

    def rewrite(**changes: object) -> None:
        doc = json.loads(json_path.read_text())
        doc.update(changes)
        reseal(json_path, doc)

    rewrite(package_version="9.0.0")
    with pytest.raises(ModelFileError, match="incompatible with this gearfault"):
        load_model(json_path)
    rewrite(package_version="0.1.0", format_version=2)
    with pytest.raises(ModelFileError, match="model format version 2"):
        load_model(json_path)
    json_path.write_text("{not json")
    with pytest.raises(ModelFileError, match="not valid JSON"):
        load_model(json_path)
    with pytest.raises(ModelFileError, match="cannot be read"):
        load_model(tmp_path / "missing")


@pytest.mark.parametrize(
    ("changes", "message"),
    [
        ({"params": None}, "field 'params' is missing or not a dict"),
        ({"arrays_file": None}, "field 'arrays_file' is missing or not a str"),
        ({"fitted": []}, "field 'fitted' is missing or not a dict"),
        ({"params": {"min_samples": "five"}}, "parameters do not fit DBSCANDiagnoser"),
    ],
)
def test_a_resealed_malformed_document_is_refused_not_crashed(tmp_path, changes, message):
    """A forger who recomputes the content hash still cannot make the loader crash."""
    est, _, _ = fitted(DBSCANDiagnoser, "section")
    json_path, _ = save_model(tmp_path / "m", est, input_spec={}, card=CARD)
    doc = json.loads(json_path.read_text())
    doc.update(changes)
    reseal(json_path, doc)
    with pytest.raises(ModelFileError, match=message):
        load_model(json_path)


@pytest.mark.parametrize(
    ("cls", "reference", "key", "value", "allowed"),
    [
        (DBSCANDiagnoser, "section", "eps_", "nan", r"\(0, inf\), finite"),
        (DBSCANDiagnoser, "section", "eps_", -1.0, r"\(0, inf\), finite"),
        (DBSCANDiagnoser, "healthy", "eps_", 0.0, r"\(0, inf\), finite"),
        (DBSCANDiagnoser, "section", "noise_eps_", "inf", r"\(0, inf\), finite"),
        (DBSCANDiagnoser, "section", "rate_", 0.0, r"\(0, inf\), finite"),
        (DBSCANDiagnoser, "section", "section_fault_share_", 1.5, r"\[0, 1\]"),
        (HDBSCANDiagnoser, "section", "eps_", "-inf", r"\(0, inf\), finite"),
        (HDBSCANDiagnoser, "healthy", "glosh_threshold_", 2.0, r"\[0, 1\]"),
        (HDBSCANDiagnoser, "section", "chaos_rule_", "nan", "any finite number"),
    ],
)
def test_a_resealed_fitted_radius_out_of_range_is_refused(
    tmp_path, cls, reference, key, value, allowed
):
    """A fitted radius no fit can give (nan, negative, infinite) is refused on load: with
    eps_ = nan the DBSCAN diagnoser called all 420 points of a cracked section faults (40 of
    them are), with its confidence intact."""
    est, _, _ = fitted(cls, reference)
    json_path, _ = save_model(tmp_path / "m", est, input_spec={}, card=CARD)
    doc = json.loads(json_path.read_text())
    name = key
    if key == "chaos_rule_":
        name = "divergence_threshold"
        doc["fitted"][key][name] = value
    else:
        doc["fitted"][key] = value
    reseal(json_path, doc)
    with pytest.raises(
        ModelFileError, match=rf"fitted {name} = .* is out of range; allowed {allowed}"
    ):
        load_model(json_path)


@pytest.mark.parametrize("cls", [DBSCANDiagnoser, HDBSCANDiagnoser])
def test_a_file_from_before_crack_arc_behaves_as_it_did(tmp_path, cls):
    """A file without the ``crack_arc`` option loads with it off, as it was written."""
    X, g = healthy_training()
    est = cls(strobes_per_revolution=Z, eps=2e-3, noise_eps=3.0, section_fault_share=0.02)
    est.fit(X, None, g)
    json_path, _ = save_model(tmp_path / "m", est, input_spec={}, card=CARD)
    old = load_as_written_before(json_path, "crack_arc")
    assert old.crack_arc is False
    offsets = crack_offsets(0.02, 0.6)
    offsets[12] = 6e-3  # one fault tooth off the crack's arc
    before = est.set_params(crack_arc=False).diagnose(section(offsets))
    assert np.array_equal(old.diagnose(section(offsets)).point_labels, before.point_labels)
    assert before.point_labels[12] == "fault"


@pytest.mark.parametrize("cls", [DBSCANDiagnoser, HDBSCANDiagnoser])
def test_a_file_from_before_the_relaxation_centre_behaves_as_it_did(tmp_path, cls):
    """A file without the ``relaxation_centre`` option (nor its two fitted values) loads with
    it off and measures a cracked revolution from its cluster centre, as it was written; a
    current file keeps the fitted range and the labels."""
    X, g, y = labelled_training(crack_noise_a=2e-3)
    est = cls(strobes_per_revolution=Z, eps=2e-3, noise_eps=3.0, section_fault_share=0.02)
    est.fit(X, y, g)
    sec = spiral_section(spiral_offsets(0.05, 0.8, turn=0.15))
    json_path, _ = save_model(tmp_path / "now", est, input_spec={}, card=CARD)
    now = load_model(json_path).estimator
    assert now.relaxation_centre is True
    assert now.relaxation_training_sections_ == 1
    assert now.relaxation_noise_limit_ == est.relaxation_noise_limit_ > 0.05
    assert np.array_equal(now.diagnose(sec).point_labels, est.diagnose(sec).point_labels)
    old = load_as_written_before(
        json_path,
        "relaxation_centre",
        fitted=("relaxation_noise_limit_", "relaxation_training_sections_"),
    )
    assert old.relaxation_centre is False
    before = est.set_params(relaxation_centre=False).diagnose(sec).point_labels
    assert np.array_equal(old.diagnose(sec).point_labels, before)
    assert not np.array_equal(before, now.diagnose(sec).point_labels)


def long_period_orbit() -> np.ndarray:
    """A healthy orbit that repeats after 4 revolutions, seen through 1e-3 A of noise."""
    return circle_section(circle_offsets(), 1e-3, seed=2)


def kicked_torus_section() -> np.ndarray:
    """A torus whose strobe map changes at one tooth (a 5e-3 A kick, 1e-3 A of noise)."""
    scale = np.array([AMPLITUDE, OMEGA * AMPLITUDE])
    return CENTRE + kicked_torus(5e-3, 1e-3, np.random.default_rng(4)) * scale


@pytest.mark.parametrize("cls", [DBSCANDiagnoser, HDBSCANDiagnoser])
@pytest.mark.parametrize(
    ("option", "make_section", "now_label", "before_label"),
    [
        ("revolution_profile", long_period_orbit, "healthy", "faulty"),
        ("torus_map", kicked_torus_section, "faulty", "healthy"),
    ],
)
def test_a_file_from_before_an_option_behaves_as_it_did(
    tmp_path, cls, option, make_section, now_label, before_label
):
    """A file without the option loads with it off and labels a section as it did when
    written; a current file labels it as the option does: a healthy orbit that repeats after 4
    revolutions (``revolution_profile``: healthy, faulty before) and a torus whose strobe map
    changes at one tooth (``torus_map``: faulty, healthy before)."""
    X, g = healthy_training()
    est = cls(strobes_per_revolution=Z, eps=2e-3, noise_eps=3.0, section_fault_share=0.02)
    est.fit(X, None, g)
    sec = make_section()
    json_path, _ = save_model(tmp_path / "now", est, input_spec={}, card=CARD)
    now = load_model(json_path).estimator
    assert getattr(now, option) is True
    assert now.diagnose(sec).section_labels[0] == now_label
    old = load_as_written_before(json_path, option)
    assert getattr(old, option) is False
    before = est.set_params(**{option: False}).diagnose(sec)
    assert before.section_labels[0] == before_label
    assert np.array_equal(old.diagnose(sec).point_labels, before.point_labels)
    assert old.diagnose(sec).section_labels[0] == before_label


@pytest.mark.parametrize("cls", [DBSCANDiagnoser, HDBSCANDiagnoser])
def test_subperiod_significance_is_kept_by_the_file_and_old_files_use_10_3(tmp_path, cls):
    """A model saved with ``subperiod_significance=0.05`` loads with it and calls a small
    crack on a noisy period-3 orbit faulty; the same file without the key (as written before
    the option) loads with 10⁻³, the level it used, and clears the crack as before."""
    X, g = healthy_training()
    est = cls(strobes_per_revolution=Z, eps=2e-3, noise_eps=3.0, section_fault_share=0.02)
    est.set_params(subperiod_significance=0.05).fit(X, None, g)
    scale = np.array([AMPLITUDE, OMEGA * AMPLITUDE])
    sec = CENTRE + period3_section(0.006, np.random.default_rng(2)) * scale
    json_path, _ = save_model(tmp_path / "now", est, input_spec={}, card=CARD)
    now = load_model(json_path).estimator
    assert now.subperiod_significance == 0.05
    assert now.diagnose(sec).section_labels[0] == "faulty"
    old = load_as_written_before(json_path, "subperiod_significance")
    assert old.subperiod_significance == 1e-3
    before = est.set_params(subperiod_significance=1e-3).diagnose(sec)
    assert before.section_labels[0] == "healthy"
    assert np.array_equal(old.diagnose(sec).point_labels, before.point_labels)


def test_version_rule_and_paths():
    assert versions_compatible("0.1.0", "0.1.7")
    assert not versions_compatible("0.1.0", "0.2.0")
    assert versions_compatible("1.2.0", "1.5.1")
    assert not versions_compatible("1.2.0", "2.0.0")
    assert not versions_compatible("x", "0.1.0")
    j, n = model_paths("models/ref.json")
    assert (j.name, n.name) == ("ref.json", "ref.npz")
