"""``emacorr frf`` and ``emacorr fit`` end to end on the real plate file and the synthetic system.

Oracles: the published plate peaks (tests/data/PROVENANCE.md, 128 / 212 / 269 / 350 / 456 Hz,
3 % tolerance as in test_real_plate) and the synthetic system's exact modes.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

import emacorr
from emacorr.cli import main

DATA = Path(__file__).resolve().parents[1] / "data" / "mssp-image-tutorial" / "view_0.hdf5"


def _run(capsys, argv):
    rc = main(argv)
    out = capsys.readouterr()
    return rc, out.out, out.err


def test_frf_then_fit_json_plots_and_uff55(tmp_path, capsys):
    frf_path = tmp_path / "plate.uff"
    rc, out, err = _run(capsys, ["frf", str(DATA), "--input", "force", "--output", "acc", "--df-hz", "2",
                                 "--f-max-hz", "1000", "--response-dofs", "2:+Z", "--reference-dofs", "1:+Z",
                                 "--out", str(frf_path), "--json"])
    assert rc == 0, err
    info = json.loads(out)
    assert info["frf"]["kind"] == "accelerance" and info["frf"]["df_hz"] == 2.0
    assert info["coherence"]["median"] > 0.8
    back = emacorr.read(frf_path).frf
    assert (back.shape == (1, 1, 500) and back.coherence is None) or back.coherence.shape == back.shape

    modes_path = tmp_path / "modes.uff"
    plots = tmp_path / "plots"
    rc, out, err = _run(capsys, ["fit", str(frf_path), "--band", "80", "500", "--max-order", "40",
                                 "--out", str(modes_path), "--plot", str(plots), "--json"])
    assert rc == 0, err
    res = json.loads(out)  # ONE object
    # issue #10 added the order range, the bands, the rejected columns, the warnings and the refinement
    assert set(res) == {"modes", "reconstruction_error", "elapsed_s", "written", "order_range", "band_hz",
                        "fit_band_hz", "rejected_columns", "warnings", "refinement"}
    assert {"refined", "frequency_shift"} <= set(res["modes"][0])
    assert res["refinement"]["misfit_after"] <= res["refinement"]["misfit_before"]
    listed = [str(plots / n) for n in ("stabilization.png", "cmif.png", "frf_overlay.png", "coherence.png")]
    assert res["written"] == [*listed, str(modes_path)]  # issue #17: every file written is listed
    assert [ln.split(" (")[0] for ln in err.splitlines() if ln.startswith("emacorr: wrote ")] == \
        [f"emacorr: wrote {x}" for x in res["written"]]
    f = np.array([m["frequency_hz"] for m in res["modes"]])
    assert len(f) == 5
    np.testing.assert_allclose(f, [128, 212, 269, 350, 456], rtol=0.03)
    assert all(set(m) == {"frequency_hz", "damping_ratio", "mpc", "mcf", "mpd_deg", "confidence", "n_orders",
                          "onset_order", "share", "refined", "frequency_shift"} for m in res["modes"])
    assert res["order_range"]["source"] == "user" and res["order_range"]["max_order"] == 40
    assert res["reconstruction_error"] < 0.15
    m = emacorr.read(modes_path).modes
    np.testing.assert_allclose(m.frequency_hz, f, rtol=1e-4)
    for name in ("stabilization.png", "cmif.png", "frf_overlay.png", "coherence.png"):
        assert (plots / name).stat().st_size > 10_000

    rc, out, err = _run(capsys, ["fit", str(frf_path), "--band", "80", "500", "--modes", "128,350", "--json"])
    assert rc == 0, err
    f2 = [m["frequency_hz"] for m in json.loads(out)["modes"]]
    np.testing.assert_allclose(f2, [128, 350], rtol=0.03)


def test_cli_errors_name_the_cause(tmp_path, capsys):
    rc, out, err = _run(capsys, ["fit", str(DATA), "--band", "80", "500"])
    assert rc == 2 and "holds no FRFs" in err and "emacorr frf" in err
    rc, out, err = _run(capsys, ["frf", str(DATA), "--input", "nope", "--output", "acc"])
    assert rc == 2 and "'nope'" in err
    frf_path = tmp_path / "p.uff"
    assert main(["frf", str(DATA), "--input", "force", "--output", "acc", "--out", str(frf_path)]) == 0
    capsys.readouterr()
    rc, out, err = _run(capsys, ["fit", str(frf_path), "--band", "20000", "30000"])
    assert rc == 2 and "outside the data" in err
    assert out == ""


def test_synthetic_round_trip_through_uff(tmp_path, mck, capsys):
    """Synthetic FRFs written as UFF 58 and fitted by the CLI give the exact frequencies (1e-5:
    the UFF file stores single precision ... or double, either way well inside)."""
    from emacorr.io import write

    p = tmp_path / "syn.uff"
    frf = mck["frf"].band(90, 1000)
    write(p, frf=frf.select(responses=frf.responses[:30]))
    rc, out, err = _run(capsys, ["fit", str(p), "--band", "90", "1000", "--max-order", "40", "--json"])
    assert rc == 0, err
    f = np.array([m["frequency_hz"] for m in json.loads(out)["modes"]])
    t = mck["truth"].frequency_hz
    assert len(f) == len(t)
    np.testing.assert_allclose(f, t, rtol=1e-5)


def test_fit_with_geometry_writes_it_with_the_modes(tmp_path, mck, capsys):
    """--geometry merges a geometry file; --out writes UFF 55 plus the nodes, and the importer
    reads both back (nodes and the mode frequencies of the synthetic truth)."""
    from emacorr import Geometry
    from emacorr.io import write

    frf = mck["frf"].band(90, 1000)
    idx = sorted(set(range(20)) | set(mck["refs"].tolist()))
    sub = frf.select(responses=frf.responses[idx])
    nodes = sub.responses.node
    geo = Geometry(nodes, np.column_stack([nodes * 0.01, np.zeros(len(nodes)), np.zeros(len(nodes))]))
    p_frf, p_geo, p_out = tmp_path / "f.uff", tmp_path / "g.uff", tmp_path / "m.uff"
    write(p_frf, frf=sub)
    write(p_geo, geometry=geo)
    rc, out, err = _run(capsys, ["fit", str(p_frf), "--geometry", str(p_geo), "--band", "90", "1000",
                                 "--max-order", "40", "--out", str(p_out)])
    assert rc == 0, err
    back = emacorr.read(p_out)
    assert back.geometry is not None and back.geometry.n_nodes == len(nodes)
    np.testing.assert_allclose(back.modes.frequency_hz, mck["truth"].frequency_hz, rtol=1e-5)
    assert "unit_modal_mass" in out
