"""Run data in: UFF 58 / HDF5 / CSV with the speed per record, per file or from a tachometer, and the
bad inputs of issue #14 (each a clear error naming the file and what is missing)."""

import numpy as np
import pytest
from synth import constant_speed, linear_runup

import emacorr
from emacorr.errors import DimensionError, EmacorrError, ParameterError
from emacorr.operating import order_track, read_run
from emacorr.operating.files import write_run_hdf5, write_run_uff

ORD = {28: (2.0, 1.0, 0.3)}


def _sets(speeds=(1000.0, 1500.0)):
    return [constant_speed(s, 0.5, ORD, {})[0] for s in speeds]


def test_uff_speed_per_record(tmp_path):
    """One binary UFF file of two speeds (different record lengths): two records, speeds from the ID
    lines, DOFs (with their signs) from the records, order 28 = 2.0 / 1.0 exactly (constant speed,
    whole revolutions)."""
    a, b = _sets()
    b = b.select([0, 1])
    from dataclasses import replace
    b = replace(b, data=b.data[:, :10000])
    p = write_run_uff(tmp_path / "run.ufb", [(a, 1000.0), (b, 1500.0)])
    run = read_run(p)
    assert list(run.speeds_rpm) == [1000.0, 1500.0]
    assert [r.speed_source for r in run.records] == ["record", "record"]
    assert run.dofs.labels() == ["5:+X", "9:-Z"]
    tr = order_track(run, [28])
    np.testing.assert_allclose(tr.of(28), [[2.0, 1.0], [2.0, 1.0]], rtol=2e-3)


def test_hdf5_groups_and_file_speed(tmp_path):
    a, b = _sets()
    p = write_run_hdf5(tmp_path / "run.h5", [(a, 1000.0), (b, 1500.0)])
    run = read_run(p)
    assert list(run.speeds_rpm) == [1000.0, 1500.0] and run.dofs.labels() == ["5:+X", "9:-Z"]
    assert emacorr.read(p).time.n_channels == 2  # the generic reader reads the first group
    q = write_run_hdf5(tmp_path / "one.h5", [(a, None)])
    with pytest.raises(ParameterError, match=r"one\.h5.*no speed information"):
        read_run(q)
    assert read_run(q, speed_rpm=1000.0).records[0].speed_source == "option"


def test_csv_speed_line(tmp_path):
    a, _ = _sets()
    p = tmp_path / "r.csv"
    emacorr.io.write(p, time=a)
    text = p.read_text()
    p.write_text("# speed_rpm: 1000\n" + text)
    run = read_run(p)
    assert run.records[0].speed_rpm == 1000.0 and run.records[0].speed_source == "file"
    np.testing.assert_allclose(order_track(run, [28]).of(28), [[2.0, 1.0]], rtol=2e-3)


def test_tacho_runup_in_bins(tmp_path):
    ts, *_ = linear_runup(600.0, 1800.0, 4.0)
    p = write_run_hdf5(tmp_path / "runup.h5", [(ts, None)])
    run = read_run(p, bin_rpm=200.0)
    assert run.channels == ("acc_end", "acc_top")
    s = run.speeds_rpm  # each bin's mean speed within its bin (centres 800, 1000, ... 1800)
    assert len(s) >= 5 and np.all(np.abs(s - 200 * np.round(s / 200)) <= 100)
    assert len(set(np.round(s / 200))) == len(s) and run.records[0].speed_source == "tachometer"


def test_coast_down_in_bins():
    """A coast-down (1800 -> 600 rpm) cuts the same way; the run is sorted by speed; order 56 = 0.5 within 1 %."""
    from emacorr.operating import record_from_tacho, split_speed_bins
    from emacorr.operating.run import OperatingRun

    ts, *_ = linear_runup(1800.0, 600.0, 4.0)
    bins = split_speed_bins(record_from_tacho(ts, "tacho", 1, source="coast.h5"), bin_rpm=200.0)
    assert np.all(np.diff([b.speed_rpm for b in bins]) < 0)  # in time order: falling
    run = OperatingRun.of(bins)
    assert np.all(np.diff(run.speeds_rpm) > 0) and run.records[0].source.startswith("coast.h5 [") and "rpm bin]" in run.records[0].source
    np.testing.assert_allclose(order_track(run, [56]).of(56)[:, 0], 0.5, rtol=1e-2)


def test_no_speed_information(tmp_path):
    a, _ = _sets()
    p = tmp_path / "nospeed.csv"
    emacorr.io.write(p, time=a)
    with pytest.raises(ParameterError) as e:
        read_run(p)
    msg = str(e.value)
    assert "nospeed.csv" in msg and "no speed information" in msg and "tachometer" in msg


def test_tacho_without_pulses(tmp_path):
    ts, _ = constant_speed(1500.0, 0.5, ORD, {}, tacho=True)
    from dataclasses import replace
    d = np.array(ts.data)
    d[2] = 0.0
    p = write_run_hdf5(tmp_path / "deadtacho.h5", [(replace(ts, data=d), None)])
    with pytest.raises(ParameterError, match=r"deadtacho\.h5.*tachometer channel 'tacho'.*no pulses"):
        read_run(p)
    with pytest.raises(ParameterError, match=r"deadtacho\.h5.*'rpm_in' \(--tacho\) not found"):
        read_run(p, tacho="rpm_in")


def test_mismatched_sensors(tmp_path):
    a, b = _sets()
    p = write_run_hdf5(tmp_path / "a.h5", [(a, 1000.0)])
    q = write_run_hdf5(tmp_path / "b.h5", [(b.select([0]), 1500.0)])
    with pytest.raises(DimensionError, match=r"b\.h5.*channels \['acc_end'\] differ.*a\.h5"):
        read_run([p, q])


def test_sample_rate_below_twice_order_frequency(tmp_path):
    ts, _ = constant_speed(3000.0, 0.5, {28: (1.0, 1.0, 0.0)}, {}, fs=4000.0)
    p = write_run_hdf5(tmp_path / "slow.h5", [(ts, 3000.0)])
    run = read_run(p)
    with pytest.raises(ParameterError) as e:
        order_track(run, [28, 56])
    msg = str(e.value)
    assert "slow.h5" in msg and "4000 Hz" in msg and "order 56 at 3000 rpm is 2800 Hz" in msg and "5600" in msg
    assert isinstance(e.value, EmacorrError)
