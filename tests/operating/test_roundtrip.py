"""Round trip: the simulator's own time output, written as a measurement file (HDF5 run layout, and
UFF 58b with the speed per record and one sensor's direction reversed), compared with the prediction
by `emacorr compare` gives ratio 1.000 (issue #14: +-0.1 %) at every speed and order.

The prediction's order amplitudes are the simulator's convention (rectangular window over whole
revolutions, emacorr.sim.spectra); the measured ones go through emacorr.operating's readers and
order tracking -- with the default angle grid (the simulator's samples) and with a resampled one
(1000 samples per revolution against the simulator's 1120), which must agree to 0.1 % too."""

import json
from dataclasses import replace

import numpy as np
import pytest

from emacorr.cli import main
from emacorr.dofs import Dofs
from emacorr.operating import order_track, read_run
from emacorr.operating.files import write_run_hdf5, write_run_uff
from emacorr.operating.predicted import TIME_FILE, predicted_orders, read_predicted, write_sweep_time

SPEEDS = [1500.0, 3000.0, 4500.0]
ORDERS = "28,56,84"
DOFS = Dofs.from_labels(["101:+X", "102:+Y", "103:+Z"])


@pytest.fixture(scope="module")
def simdir(tmp_path_factory):
    import sys
    from pathlib import Path

    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "sim"))
    from simrigs import two_shaft

    from emacorr.sim import RunOptions, assemble, reduce, sweep

    cfg = two_shaft(mesh="tooth")
    msys = reduce(assemble(cfg), 8000.0)
    res = sweep(msys, SPEEDS, RunOptions(record_revolutions=2), workers=1)
    d = tmp_path_factory.mktemp("sim")
    write_sweep_time(d / TIME_FILE, res, DOFS)
    return d


def _compare(capsys, *args):
    rc = main(["compare", *args, "--json"])
    cap = capsys.readouterr()
    assert rc == 0, cap.err
    return json.loads(cap.out), cap.err


def test_round_trip_ratio_one(simdir, capsys, tmp_path):
    obj, _ = _compare(capsys, "--measured", str(simdir / TIME_FILE), "--predicted", str(simdir), "--orders", ORDERS)
    assert obj["speeds_rpm"] == SPEEDS and set(obj["sensors"]) == {"x", "y", "z"}
    for s in obj["sensors"].values():
        assert set(s) == {"28", "56", "84"}
        for o in s.values():
            assert set(o) == {"measured", "predicted", "ratio", "measured_peak_rpm", "predicted_peak_rpm"}
            np.testing.assert_allclose(o["ratio"], 1.0, atol=1e-3)
            assert o["measured_peak_rpm"] == o["predicted_peak_rpm"]
            assert min(o["measured"]) > 0
    # UFF 58b, speed per record in the ID lines, sensor z mounted the other way round (103:-Z, signal negated)
    recs = []
    for r in read_run(simdir / TIME_FILE).records:
        d = np.array(r.time.data)
        d[2] *= -1
        recs.append((replace(r.time, data=d, dofs=Dofs.from_labels(["101:+X", "102:+Y", "103:-Z"]),
                             channels=("m1", "m2", "m3")), r.speed_rpm))
    uff = write_run_uff(tmp_path / "meas.ufb", recs)
    obj2, _ = _compare(capsys, "--measured", str(uff), "--predicted", str(simdir), "--orders", ORDERS)
    for s in ("x", "y", "z"):
        for k in ("28", "56", "84"):
            np.testing.assert_allclose(obj2["sensors"][s][k]["ratio"], 1.0, atol=1e-3)
            np.testing.assert_allclose(obj2["sensors"][s][k]["measured"], obj["sensors"][s][k]["measured"], rtol=1e-9)


def test_round_trip_resampled_and_signs(simdir):
    """Resampled at 1000 samples/rev (interpolation, not the samples themselves): every line within 0.1 % of
    the largest line of its sensor (the 2-revolution records have no samples beyond their ends, so the
    interpolation filter's edge error is spread over all lines); the reversed sensor's complex amplitudes
    turned back by the sign of its DOF label."""
    from emacorr.operating.compare import compare_orders

    pred = read_predicted(simdir)
    ptr = predicted_orders(pred, (28, 56, 84))
    run = read_run(simdir / TIME_FILE)
    mtr = order_track(run, (28, 56, 84), samples_per_rev=1000)
    top = ptr.amplitude_0pk.max(axis=(0, 1))
    assert np.all(np.abs(mtr.amplitude_0pk - ptr.amplitude_0pk) <= 1e-3 * top)
    flipped = replace(mtr, amplitude=mtr.amplitude * np.array([1, 1, -1]),
                      dofs=Dofs.from_labels(["101:+X", "102:+Y", "103:-Z"]))
    c = compare_orders(flipped, ptr)
    assert c.sign == (1, 1, -1)
    np.testing.assert_allclose(c.measured_complex, c.predicted_complex, rtol=1e-3, atol=1e-3 * np.abs(c.predicted).max())


def test_compare_writes_table_and_pictures(simdir, capsys, tmp_path):
    out = tmp_path / "cmp"
    obj, err = _compare(capsys, "--measured", str(simdir / TIME_FILE), "--predicted", str(simdir), "--out", str(out),
                        "--overlay-speeds", "3000")
    assert list(obj["sensors"]["x"]) == ["28", "56", "84"]  # default orders: mesh orders 1-3 x z
    names = {p.split("/")[-1] for p in obj["written"]}
    assert {"comparison.csv", "comparison.md", "orders_x.png", "orders_z.png"} <= names
    assert any(n.startswith("overlay_") for n in names)
    assert err.count("emacorr: wrote") == len(obj["written"])
    assert "no colour map" in err  # the simulator's records differ in sample rate (steps per revolution)
    assert main(["inspect", str(out / "comparison.csv")]) == 0
    assert "emacorr compare --out" in capsys.readouterr().out
    rc = main(["compare", "--measured", str(simdir / TIME_FILE), "--predicted", str(simdir), "--orders", "28,x"])
    assert rc == 2 and "--orders: expected comma-separated orders" in capsys.readouterr().err
    md = (out / "comparison.md").read_text()
    assert "predicted 0.0 % above measured" in md or "predicted 0.0 % below measured" in md


def test_mismatched_sensors_and_missing_prediction(simdir, capsys, tmp_path):
    recs = [(replace(r.time, dofs=Dofs.from_labels(["7:+X", "8:+Y", "9:+Z"]), channels=("a", "b", "c")), r.speed_rpm)
            for r in read_run(simdir / TIME_FILE).records]
    p = write_run_hdf5(tmp_path / "other.h5", recs)
    rc = main(["compare", "--measured", str(p), "--predicted", str(simdir)])
    err = capsys.readouterr().err
    assert rc == 2 and "other.h5: no channel matches a predicted sensor" in err and "7:+X" in err and "101:+X" in err
    rc = main(["compare", "--measured", str(p), "--predicted", str(tmp_path)])
    err = capsys.readouterr().err
    assert rc == 2 and f"--predicted {tmp_path}: holds no time_histories.h5" in err and "--time-histories" in err


def test_study_operating_stage(simdir, tmp_path):
    """The study's [operating] stage on the simulate entry's records: the same comparison as the CLI
    (ratio 1 in the round trip), its report section, and a section without 'measured' refused by key."""
    from emacorr.study.config import Study
    from emacorr.study.schema import StudyError, check_section
    from emacorr.study.stage import Entry, StageContext
    from emacorr.study.stages import operating

    raw = {"operating": {"measured": str(simdir / TIME_FILE), "orders": [28, 56], "overlay_speeds": [1500.0]}}
    p = tmp_path / "s.toml"
    p.write_text("")
    opts = {"operating": check_section(p, "operating", raw["operating"], operating.OPERATING, tmp_path)}
    study = Study(p, opts, raw)
    assert operating.applies(study) and not operating.applies(Study(p, opts, {}))
    out = tmp_path / "entry"
    out.mkdir()
    summary = operating.run(StageContext(study, out, {"simulate": Entry("simulate", "k", simdir, {})}))
    assert summary["speeds_rpm"] == SPEEDS and set(summary["sensors"]["x"]) == {"28", "56"}
    np.testing.assert_allclose(summary["sensors"]["z"]["56"]["ratio"], 1.0, atol=1e-3)
    files = sorted(x.name for x in out.iterdir())
    entry = Entry("operating", "k", out, {"summary": summary, "files": files})
    (sec,) = operating.report(entry, study, {})
    assert sec.id == "operating" and len(sec.tables[0].frame) == 3 * 2 and sec.figures
    bad = Study(p, {"operating": check_section(p, "operating", {"tacho": "t"}, operating.OPERATING, tmp_path)},
                {"operating": {"tacho": "t"}})
    with pytest.raises(StudyError, match=r"s\.toml: operating\.measured: expected the measured run file"):
        operating.check(bad)


def test_simulate_time_histories_option(tmp_path, capsys):
    """`emacorr simulate --out DIR --time-histories` writes DIR/time_histories.h5 (listed on stderr and in the
    JSON), which read_predicted reads: the speed, whole revolutions, the sensors with their DOF labels, and the
    prediction's mesh order on the file; the order-28 line is the JSON's mesh amplitude (same DFT line).
    Without --out the option is refused naming it."""
    from emacorr.sim.config import default_rig_path

    text = default_rig_path().read_text().replace('source = "fe"', 'source = "synthetic"\nfrequencies_hz = [658.0]', 1)
    text = text.replace('name = "driver"                  # shaft 1 of the housing (smaller y)',
                        'name = "driver"\ncentre_xy_m = [-0.04445, 0.115]', 1)
    text = text.replace('[[shafts]]\nname = "driven"', '[[shafts]]\nname = "driven"\ncentre_xy_m = [0.04445, 0.115]', 1)
    rig = tmp_path / "rig.toml"
    rig.write_text(text)
    out = tmp_path / "sim"
    rc = main(["simulate", "--config", str(rig), "--speeds", "1500", "--revolutions", "1", "--workers", "1",
               "--out", str(out), "--time-histories", "--json"])
    cap = capsys.readouterr()
    assert rc == 0, cap.err
    obj = json.loads(cap.out)
    assert str(out / TIME_FILE) in obj["written"] and f"wrote {out / TIME_FILE}" in cap.err
    pred = read_predicted(out)
    assert list(pred.speeds_rpm) == [1500.0] and list(pred.revolutions) == [1] and list(pred.mesh_orders) == [28.0]
    assert pred.sensors == tuple(obj["sensors"])
    a = predicted_orders(pred, [28]).of(28)[0]
    np.testing.assert_allclose(a, [obj["mesh_amplitude"][s][0] for s in pred.sensors], rtol=1e-9)
    rc = main(["simulate", "--config", str(rig), "--speeds", "1500", "--time-histories"])
    assert rc == 2 and "--time-histories: needs --out" in capsys.readouterr().err
