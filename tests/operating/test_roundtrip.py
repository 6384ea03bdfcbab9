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
    obj, err = _compare(capsys, "--measured", str(simdir / TIME_FILE), "--predicted", str(simdir), "--out", str(out))
    assert list(obj["sensors"]["x"]) == ["28", "56", "84"]  # default orders: mesh orders 1-3 x z
    names = {p.split("/")[-1] for p in obj["written"]}
    assert {"comparison.csv", "comparison.md", "orders_x.png", "orders_z.png"} <= names
    assert any(n.startswith("overlay_") for n in names)
    assert err.count("emacorr: wrote") == len(obj["written"])
    assert "no colour map" in err  # the simulator's records differ in sample rate (steps per revolution)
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
