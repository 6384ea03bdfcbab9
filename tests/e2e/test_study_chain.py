"""The study end to end at small size: virtual test -> fit -> FE -> correlate -> Table 2 -> select.

Oracles (none chosen by the code under test):

* identification: the as-built model's own modes (``measurements/data/housing_asbuilt_modes.uff``,
  the known truth the virtual test was synthesised from, measurements/README.md);
* correlation: the documented perturbation's effect on the FE model itself -- the nominal and
  the as-built housing solved on the same coarse mesh (20 mm, identical nodes), paired by MAC on
  all DOFs. The chain (identified modes vs nominal FE) must find the same pairs, and its Table 2
  differences must equal that effect up to the discretisation gap between the 11 mm as-built
  mesh and the 20 mm FE mesh (coarser is stiffer: measured 0.6-2 % on these modes);
* selection: the paper's rule (paired within 5 %) applied to that Table 2; the modes the
  perturbation moves by more than 5 % are left out.

Small size: the 300-1700 Hz band of the 348 FRFs (351 lines), pLSCF to order 56, a 20 mm FE mesh.
"""

from __future__ import annotations

import importlib.util
import json
from pathlib import Path

import numpy as np
import pytest

import emacorr
import emacorr.io
from emacorr.cli import main
from emacorr.correlate import correlate, mac, pair_modes
from emacorr.ema import fit
from emacorr.fe import build_housing, load_config, solve_band
from emacorr.select import choose_modes

ROOT = Path(__file__).resolve().parents[2]
DATA = ROOT / "measurements" / "data"
FRF = DATA / "housing_test_frf.uff"
GEO = DATA / "housing_test_geometry.uff"
TRUTH = DATA / "housing_asbuilt_modes.uff"
BAND = (300.0, 1700.0)
FE_TOP_HZ = 1800.0
H_COARSE = 0.02


def _as_built_config():
    spec = importlib.util.spec_from_file_location("make_virtual_test", ROOT / "measurements" / "make_virtual_test.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod.as_built_config()


def _coarse_housing_toml(path: Path) -> Path:
    """The bundled housing TOML with only the mesh size changed (sensors and all else kept)."""
    from emacorr.fe import default_config_path

    text = default_config_path().read_text()
    old = "element_size_m = 0.0125"
    assert text.count(old) == 1
    path.write_text(text.replace(old, f"element_size_m = {H_COARSE}"))
    assert load_config(path).element_size_m == H_COARSE
    return path


@pytest.fixture(scope="module")
def test_data():
    return emacorr.io.read_many([FRF, GEO])


@pytest.fixture(scope="module")
def identified(test_data):
    # the model order chosen from the data (issue #10); a fixed order 56 leaves the late 1055 Hz column
    # unconverged (damping 1.3 %) and fit warns that the ceiling limits what is found
    return fit(test_data.frf, band_hz=BAND)


@pytest.fixture(scope="module")
def fe():
    model = build_housing(load_config(element_size_m=H_COARSE))
    return model, solve_band(model, 0.0, FE_TOP_HZ)


@pytest.fixture(scope="module")
def perturbation_effect(fe):
    """{nominal FE mode index: (as-built Hz, nominal Hz)} on the same coarse mesh, paired by MAC."""
    model, nominal = fe
    built_model = build_housing(_as_built_config().with_(element_size_m=H_COARSE))
    assert np.array_equal(built_model.geometry.node_ids, model.geometry.node_ids)
    built = solve_band(built_model, 0.0, FE_TOP_HZ)
    assert built.dofs.labels() == nominal.dofs.labels()
    p = pair_modes(mac(built.shapes, nominal.shapes), built.frequency_hz, nominal.frequency_hz, min_mac=0.6)
    return {int(j): (float(built.frequency_hz[i]), float(nominal.frequency_hz[j])) for i, j in zip(p.test_index, p.fe_index)}


def test_identification_recovers_the_as_built_modes(identified):
    """Every identified mode is an as-built mode: frequency within 0.1 %, damping 1 % +- 0.05 %,
    MAC > 0.95 against the truth shape; no spurious modes; at least 6 of the 7 observable truth
    modes in the band are found (1055 Hz is barely excited by the single impact at 12:+Z; the
    1513 Hz base-plate mode moves no sensor and is not in the truth file)."""
    truth = emacorr.read(TRUTH).modes.band(*BAND)
    assert len(truth) == 7
    f = identified.modes.frequency_hz
    k = np.argmin(np.abs(f[:, None] - truth.frequency_hz[None, :]), axis=1)
    np.testing.assert_allclose(f, truth.frequency_hz[k], rtol=1e-3)
    assert len(set(k.tolist())) == len(f) >= 6
    np.testing.assert_allclose(identified.modes.damping_ratio, 0.01, atol=5e-4)
    nm = identified.normal_modes
    assert nm.dofs.labels() == truth.dofs.labels()
    m = mac(nm.real_shapes(), truth.shapes)
    assert np.all(m[np.arange(len(f)), k] > 0.95), np.round(m[np.arange(len(f)), k], 3)
    assert identified.reconstruction.overall < 0.1  # 1 % noise and the missed mode


def test_correlation_reproduces_the_perturbation(identified, test_data, fe, perturbation_effect):
    """Pairs and Table 2 differences of identified-vs-FE equal the perturbation's own effect:
    same FE partner for every identified mode; difference within [-0.5, +2.5] percentage points
    of (f_nominal - f_asbuilt) / f_asbuilt on the common mesh (the 20 mm FE mesh is stiffer than
    the 11 mm as-built one)."""
    model, nominal = fe
    corr = correlate(identified.normal_modes, nominal, test_geometry=test_data.geometry, fe_geometry=model.geometry)
    t2 = corr.table2()
    assert len(t2) == len(identified.modes)  # every identified mode pairs
    assert np.all(t2["MAC (real shapes)"] > 0.8)
    for _, row in t2.iterrows():
        j = int(row["FE mode"]) - 1
        built_hz, nominal_hz = perturbation_effect[j]
        # the identified mode is the as-built mode the perturbation moved FE mode j to
        assert abs(row["Experimental (Hz)"] - built_hz) / built_hz < 0.03
        effect_pct = (nominal_hz - built_hz) / built_hz * 100
        assert -0.5 <= row["Difference (%)"] - effect_pct <= 2.5, (j + 1, row["Difference (%)"], effect_pct)


def test_selection_applies_the_5_percent_rule(identified, test_data, fe, perturbation_effect):
    """choose_modes keeps exactly the pairs within 5 % (Table 2 differences), and leaves out the
    FE modes the perturbation itself moves by more than 5 %."""
    model, nominal = fe
    corr = correlate(identified.normal_modes, nominal, test_geometry=test_data.geometry, fe_geometry=model.geometry)
    sel = choose_modes(nominal, corr, freq_tol_pct=5.0)
    t2 = corr.table2()
    within = sorted(int(r["FE mode"]) - 1 for _, r in t2.iterrows()
                    if abs(r["Analytical (Hz)"] - r["Experimental (Hz)"]) / r["Experimental (Hz)"] <= 0.05)
    assert sorted(sel.fe_index.tolist()) == within and len(within) >= 3
    moved = [j for j, (b, n) in perturbation_effect.items() if abs(n - b) / b > 0.055]
    assert moved and not set(moved) & set(sel.fe_index.tolist())
    np.testing.assert_allclose(sel.modes.frequency_hz, nominal.frequency_hz[sel.fe_index])


def test_cli_chain_on_the_bundled_files(tmp_path, capsys, identified):
    """The same chain through the CLI the demo uses (fit -> correlate --fe housing:CONFIG -> select):
    the files it writes carry the API's numbers."""
    cfg = _coarse_housing_toml(tmp_path / "coarse.toml")
    modes = tmp_path / "test_modes.uff"
    assert main(["fit", str(FRF), "--geometry", str(GEO), "--band", *map(str, BAND),
                 "--out", str(modes), "--json"]) == 0
    fit_json = json.loads(capsys.readouterr().out)
    np.testing.assert_allclose([m["frequency_hz"] for m in fit_json["modes"]], identified.modes.frequency_hz, rtol=1e-9)
    out = tmp_path / "corr"
    assert main(["correlate", "--test", str(modes), "--fe", f"housing:{cfg}", "--fe-max-hz", str(FE_TOP_HZ),
                 "--out", str(out), "--max-pictures", "1", "--json"]) == 0
    pairs = json.loads(capsys.readouterr().out)["pairs"]
    assert len(pairs) == len(identified.modes)
    csv = (out / "table2.csv").read_text()
    assert "644.8" in csv and (out / "mac.png").stat().st_size > 10_000
    red = tmp_path / "reduced.uff"
    assert main(["select", "--test", str(modes), "--fe", f"housing:{cfg}", "--fe-max-hz", str(FE_TOP_HZ),
                 "--freq-tol-pct", "5", "--out", str(red), "--json"]) == 0
    sel = json.loads(capsys.readouterr().out)
    kept = emacorr.read(red).modes
    assert len(kept) == sel["n_selected"] >= 3
    assert all(abs(r["fe_hz"] - r["test_hz"]) / r["test_hz"] <= 0.05 for r in sel["selected"])
    assert kept.scaling == "unit_modal_mass"


def test_simulation_with_the_reduced_casing_has_the_mesh_line(tmp_path, identified, test_data, fe):
    """The reduced casing mode set of the chain drives a short simulation (2 speeds, 4 recorded
    revolutions). Oracle: gear kinematics -- the mesh line sits at z x rpm / 60 with z = 28 teeth
    (paper Table 1); in each casing spectrum the largest line above 0.2 x mesh frequency is a mesh
    harmonic (spectrum over an integer number of revolutions, so the harmonics fall on bins),
    and the fundamental stands more than 100 x above the median line."""
    from dataclasses import replace

    from emacorr.sim.config import build_rig, default_rig_path, load_rig
    from emacorr.sim.model import assemble, reduce
    from emacorr.sim.sweep import sweep

    model, nominal = fe
    corr = correlate(identified.normal_modes, nominal, test_geometry=test_data.geometry, fe_geometry=model.geometry)
    reduced = choose_modes(nominal, corr, freq_tol_pct=5.0).modes
    housing = _coarse_housing_toml(tmp_path / "coarse.toml")
    text = default_rig_path().read_text()
    assert 'housing = ""' in text
    rig = tmp_path / "rig.toml"
    rig.write_text(text.replace('housing = ""', f'housing = "{housing.as_posix()}"', 1))
    spec = load_rig(rig)
    msys = reduce(assemble(build_rig(spec, casing_modes=reduced)), spec.rotor_mode_cutoff_hz)
    rpm = np.array([1500.0, 4500.0])
    res = sweep(msys, rpm, replace(spec.run, record_revolutions=4, max_runin_revolutions=20), workers=1)
    np.testing.assert_allclose(res.speeds_rpm, rpm)
    assert res.mesh_orders[0] == 28
    for r, (f, a) in zip(res.speeds_rpm, res.spectra()):
        f_mesh = 28 * r / 60.0
        k = int(np.argmin(np.abs(f - f_mesh)))
        assert abs(f[k] - f_mesh) < 1e-6 * f_mesh
        for s in range(a.shape[0]):
            above = f > 0.2 * f_mesh
            top = f[above][np.argmax(a[s, above])]
            assert abs(top / f_mesh - round(top / f_mesh)) < 1e-6, (r, s, top)
            assert a[s, k] > 100 * np.median(a[s, 1:])
