"""`emacorr select` end to end: correlate, choose, write UFF 55, read it back."""

import json

import numpy as np
from correlate.synth import plate, plate_modes, subsample_test

import emacorr
from emacorr.cli import main
from emacorr.io import write


def test_select_cli_writes_uff55(tmp_path, capsys):
    """Synthetic truth: test = 5 of 8 plate modes with frequencies moved by up to 3 %; at the
    default 5 % tolerance exactly those 5 FE modes are written (unit modal mass, ascending),
    and read back equal; at 0 % none qualifies: exit 2, nothing written."""
    rng = np.random.default_rng(5)
    geom = plate(12, 8)
    fe = plate_modes(geom, 8)
    import dataclasses

    fe = dataclasses.replace(fe, scaling="unit_modal_mass")
    test, tgeom, _src = subsample_test(rng, fe, geom, n_nodes=30, between=0.0, mode_subset=[0, 2, 3, 5, 7])
    write(tmp_path / "fe.uff", modes=fe, geometry=geom)
    write(tmp_path / "test.uff", modes=test, geometry=tgeom)
    out = tmp_path / "sel.uff"
    rc = main(["select", "--test", str(tmp_path / "test.uff"), "--fe", str(tmp_path / "fe.uff"),
               "--out", str(out), "--json"])
    obj = json.loads(capsys.readouterr().out)
    assert rc == 0 and obj["n_selected"] == 5 and obj["n_fe_modes"] == 8
    assert [r["fe_mode"] for r in obj["selected"]] == [1, 3, 4, 6, 8]
    back = emacorr.read(out).modes
    np.testing.assert_allclose(back.frequency_hz, fe.frequency_hz[[0, 2, 3, 5, 7]], rtol=1e-6)
    np.testing.assert_allclose(back.at(fe.dofs).shapes, fe.shapes[:, [0, 2, 3, 5, 7]], rtol=1e-5, atol=1e-8)
    rc = main(["select", "--test", str(tmp_path / "test.uff"), "--fe", str(tmp_path / "fe.uff"),
               "--out", str(tmp_path / "none.uff"), "--freq-tol-pct", "0"])
    assert rc == 2 and "no FE mode" in capsys.readouterr().err
    assert not (tmp_path / "none.uff").exists()
    rc = main(["select", "--test", str(tmp_path / "test.uff"), "--fe", str(tmp_path / "fe.uff"),
               "--out", str(tmp_path / "x.uff"), "--min-flex-fraction", "0.2"])
    assert rc == 2 and "--bearing-dofs" in capsys.readouterr().err
    # every FE mode left out has a reason (the 3 plate modes the test did not measure: not paired)
    rc = main(["select", "--test", str(tmp_path / "test.uff"), "--fe", str(tmp_path / "fe.uff"),
               "--out", str(out), "--json"])
    obj = json.loads(capsys.readouterr().out)
    assert [r["fe_mode"] for r in obj["left_out"]] == [2, 5, 7]
    assert all(r["reason"].startswith("not paired") for r in obj["left_out"])
    rc = main(["select", "--test", str(tmp_path / "test.uff"), "--fe", str(tmp_path / "fe.uff"),
               "--out", str(tmp_path / "x.uff"), "--rule", "modes"])
    assert rc == 2 and "--rule modes needs --modes" in capsys.readouterr().err
    rc = main(["select", "--test", str(tmp_path / "test.uff"), "--fe", str(tmp_path / "fe.uff"),
               "--out", str(tmp_path / "x.uff"), "--rule", "modes", "--modes", "1,x"])
    assert rc == 2 and "--modes: expected comma-separated FE mode numbers" in capsys.readouterr().err
    assert not (tmp_path / "x.uff").exists()


def test_mode_numbers_beyond_the_reference_are_refused_before_the_sweep(tmp_path, capsys):
    """Outside review: `--rule modes --modes 1,99` ran the reference sweep for minutes before the
    numbers were checked.  The reference casing's modes are known once its band is solved (the
    default rig: 0 to the automatic band); 99 lies beyond them and is refused then, naming the option."""
    test = str(__import__("pathlib").Path(__file__).resolve().parents[2] / "measurements" / "data"
               / "housing_asbuilt_modes.uff")
    rc = main(["select", "--test", test, "--fe", "housing", "--out", str(tmp_path / "x.uff"), "--rule", "modes",
               "--modes", "1,999", "--speeds", "1500", "--revolutions", "1"])
    err = capsys.readouterr().err
    assert rc == 2 and "--modes: [999] are not modes of the reference casing" in err, err
    assert not (tmp_path / "x.uff").exists()
