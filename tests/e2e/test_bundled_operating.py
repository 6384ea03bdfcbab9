"""The bundled virtual operating measurement (measurements/data/operating_asbuilt.h5) against its recipe
(measurements/make_virtual_operating.py, measurements/README.md) and its stated truth
(operating_asbuilt_info.json: the as-built simulation's mesh-order lines before the acquisition).

Tolerances from the recipe's physics, not bits:
* tachometer speed: the record's mean speed over its whole revolutions within 0.1 % of the true mean over
  the script's span (the two spans differ by at most a few revolutions of a 0.25 % ripple at >= 1.3 Hz);
  within 0.5 % of the set speed (offset <= 0.3 % plus the ripple);
* order amplitudes: white noise of 1 % of the channel RMS (+ 0.01 m/s^2) leaves 2 sigma / sqrt(N) on a
  line, N >= 12 800 samples: < 2e-4 of the channel RMS; the resampling 2e-4 of a line; float32 storage
  6e-8.  So every tracked line within 0.3 % of the largest line of its order and sensor, and lines above
  a tenth of it within 1 %.
"""

from __future__ import annotations

import json
from pathlib import Path

import h5py
import numpy as np
import pytest

from emacorr.operating import order_track, read_run

ROOT = Path(__file__).resolve().parents[2]
DATA = ROOT / "measurements" / "data"
RUN = DATA / "operating_asbuilt.h5"
INFO = json.loads((DATA / "operating_asbuilt_info.json").read_text())
SENSORS = ("acc_end", "acc_side", "acc_top")


@pytest.fixture(scope="module")
def tracked():
    run = read_run(RUN)
    return run, order_track(run, (28, 56, 84))


def test_labelled_synthetic_and_small():
    assert RUN.stat().st_size <= 8_000_000 and RUN.stat().st_size == INFO["size_bytes"]
    with h5py.File(RUN, "r") as fh:
        assert fh.attrs["synthetic"] == 1 and "SYNTHETIC" in fh.attrs["description"]
        groups = sorted(fh)
        assert len(groups) == 12
        g = fh[groups[0]]
        assert "speed_rpm" not in g.attrs and "set_speed_rpm" in g.attrs  # the speed is the tachometer's
        assert float(g["sample_rate"][()]) == 25600.0 and g["data"].dtype == np.float32
    assert INFO["synthetic"] is True and INFO["channels"] == [*SENSORS, "tacho"]


def test_speed_from_the_tachometer(tracked):
    run, tr = tracked
    assert [r.speed_source for r in run.records] == ["tachometer"] * 12 and run.channels == SENSORS
    true = np.array([r["mean_speed_rpm"] for r in INFO["records"]])
    sets = np.array([r["set_speed_rpm"] for r in INFO["records"]])
    np.testing.assert_allclose(tr.speeds_rpm, true, rtol=1e-3)
    np.testing.assert_allclose(tr.speeds_rpm, sets, rtol=5e-3)
    assert list(sets) == list(np.arange(500.0, 6001.0, 500.0))
    assert run.dofs.labels() == INFO["dofs"][:3]


def test_mesh_order_lines_are_the_as_built_simulation(tracked):
    _, tr = tracked
    for o, k in enumerate(("28", "56", "84")):
        truth = np.array([[r["mesh_order_0pk_m_s2"][k][s] for s in SENSORS] for r in INFO["records"]])
        top = truth.max(axis=0)
        got = tr.amplitude_0pk[o]
        assert np.all(np.abs(got - truth) <= 3e-3 * top), k
        big = truth > 0.1 * top
        np.testing.assert_allclose(got[big], truth[big], rtol=1e-2)


def test_docs_quote_the_generated_comparison(tracked):
    """docs/operating.md quotes docs/data/operating/comparison.md (made by docs/make_operating_comparison.py)
    line for line, and that file's measured column is what the bundled file gives now (rtol 1e-4: the table
    prints 4 digits, the CSV 8)."""
    import csv

    gen = ROOT / "docs" / "data" / "operating"
    md = (gen / "comparison.md").read_text().splitlines()
    doc = (ROOT / "docs" / "operating.md").read_text().splitlines()
    quoted = [ln for ln in doc if ln.startswith(("- acc_", "| acc_"))]
    assert len(quoted) >= 8
    for ln in quoted:
        assert ln in md, ln
    import re

    readme = (ROOT / "README.md").read_text()
    phrases = re.findall(r"at \d+ rpm predicted [\d.]+ % (?:above|below) measured", readme)
    assert len(phrases) >= 2
    text = "\n".join(md)
    for ph in phrases[1:]:  # the first is the paper's own example ("3 % above")
        assert ph in text, ph
    assert "acc_top order 28: measured peak 4000 rpm" in text and "predicted peak 1500 rpm" in text
    _, tr = tracked
    rows = list(csv.DictReader(ln for ln in (gen / "comparison.csv").read_text().splitlines() if not ln.startswith("#")))
    assert len(rows) == 3 * 3 * 12
    for r in rows:
        o = ("28", "56", "84").index(r["order"])
        i = int(np.argmin(np.abs(tr.speeds_rpm - float(r["speed_rpm"]))))
        s = SENSORS.index(r["sensor"])
        assert float(r["measured_0pk"]) == pytest.approx(tr.amplitude_0pk[o, i, s], rel=1e-4)
        assert float(r["ratio"]) == pytest.approx(float(r["predicted_0pk"]) / float(r["measured_0pk"]), rel=1e-6)
