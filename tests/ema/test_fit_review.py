"""Issue #10, outside review of the automatic fit: the documented plate fit, order-plan wording,
the empty-band warning.

Truth: the five published plate modes near 126, 214, 264, 348, 451 Hz (docs/ema.md, the
mssp-image-tutorial data of tests/data); the as-built modes of the virtual housing test
(measurements/data/housing_test_info.json).
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from emacorr.cli import main

ROOT = Path(__file__).resolve().parents[2]
DATA = ROOT / "tests" / "data" / "mssp-image-tutorial" / "view_0.hdf5"
PLATE_HZ = [126, 214, 264, 348, 451]


@pytest.fixture(scope="module")
def plate_uff(tmp_path_factory):
    p = tmp_path_factory.mktemp("plate") / "plate.uff"
    assert main(["frf", str(DATA), "--input", "force", "--output", "acc", "--df-hz", "2", "--f-max-hz", "1000",
                 "--response-dofs", "2:+Z", "--reference-dofs", "1:+Z", "--out", str(p), "--quiet"]) == 0
    return p


def _fit_json(capsys, argv):
    capsys.readouterr()
    assert main(["fit", *argv, "--json"]) == 0
    out = capsys.readouterr()
    return json.loads(out.out), out.err


def test_plate_documented_band_gives_the_five_modes(plate_uff, capsys):
    """docs/ema.md: 80-500 Hz with default options gives the five published modes and nothing
    else (review: 10 modes at order 141, computational columns of the single FRF kept)."""
    d, _err = _fit_json(capsys, [str(plate_uff), "--band", "80", "500"])
    f = np.array([m["frequency_hz"] for m in d["modes"]])
    assert len(f) == 5, np.round(f, 1)
    assert np.all(np.abs(f - PLATE_HZ) <= 0.01 * np.array(PLATE_HZ)), np.round(f, 1)
    assert d["reconstruction_error"] <= 0.15
    assert any(r["reason"] == "weak" for r in d["rejected_columns"])


def test_plan_does_not_quote_a_rank_of_a_single_frf(plate_uff, capsys):
    """One FRF has rank 1 whatever it holds: the plan must not print 'FRF matrix rank 0'."""
    d, _err = _fit_json(capsys, [str(plate_uff), "--band", "80", "500"])
    assert "rank 0" not in d["order_range"]["reason"]
    assert "rank not used" in d["order_range"]["reason"]


def test_empty_band_warning_names_the_rejected_columns_and_the_clipped_band():
    """Housing test, --band 3100 3300: the data end at 3200 Hz (housing_test_info.json
    frequency_axis_hz) and the as-built 3103.73 Hz mode sits 3 % below that edge.  When no mode
    passes, the warning quotes the band fitted (3100..3200) and names the stable columns rejected
    in it, not a bare 'no mode'."""
    import warnings

    import emacorr.io
    from emacorr.ema import fit

    frf = emacorr.io.read(ROOT / "measurements" / "data" / "housing_test_frf.uff").frf
    with warnings.catch_warnings(record=True) as w:
        warnings.simplefilter("always")
        r = fit(frf, band_hz=(3100.0, 3300.0))
    msgs = [str(x.message) for x in w if "no mode" in str(x.message)]
    if len(r.modes):  # the 3103.73 Hz mode found: then nothing to warn about
        assert abs(r.modes.frequency_hz[0] - 3103.73) <= 1e-3 * 3103.73
        assert not msgs
        return
    assert len(msgs) == 1, [str(x.message) for x in w]
    assert "3100..3200 Hz" in msgs[0] and "3300" not in msgs[0]
    band_rej = [x for x in r.rejected if 3100 <= x.frequency_hz <= 3200 and x.reason != "out_of_band"]
    assert band_rej, "a stable column of the 3103.73 Hz mode exists in the band"
    assert f"{band_rej[0].frequency_hz:.1f} Hz" in msgs[0] or any(f"{x.frequency_hz:.1f} Hz" in msgs[0] for x in band_rej)
