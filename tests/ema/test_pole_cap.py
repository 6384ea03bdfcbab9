"""Outside review (HIGH 1): the cap on the stable poles clustered (``select_poles(max_poles=6000)``) must not
change the modes.  It used to keep the poles of the highest orders only while the "short" threshold still
counted all solved orders, so every column started at the truncation order and true modes were rejected.

Truth: the as-built modes of the virtual housing test (measurements/data/housing_test_info.json) and the
poles of a seeded random M, C, K system (tests/ema/_random_mck.py).
"""

from __future__ import annotations

import json
import warnings
from pathlib import Path

import numpy as np
import pytest
from _random_mck import make, match

from emacorr.ema import fit
from emacorr.errors import EmacorrWarning
from emacorr.io import read

ROOT = Path(__file__).resolve().parents[2]
DATA = ROOT / "measurements" / "data"


@pytest.fixture(scope="module")
def housing():
    return read(DATA / "housing_test_frf.uff").frf


def test_cap_does_not_change_the_housing_modes(housing):
    """400-3000 Hz at orders up to 200 (8466 stable poles, above the 6000 cap): the same modes as with no
    cap; before the fix 10 modes (reconstruction 0.29, every onset at order 113/114) against 18 (0.037)."""
    truth = np.array(json.loads((DATA / "housing_test_info.json").read_text())["as_built_modes_hz"])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", EmacorrWarning)
        capped = fit(housing, band_hz=(400, 3000), max_order=200)
        full = fit(housing, band_hz=(400, 3000), max_order=200, select_kw={"max_poles": 100_000})
    fc, ff = np.asarray(capped.modes.frequency_hz), np.asarray(full.modes.frequency_hz)
    assert len(fc) == len(ff) >= 17
    np.testing.assert_allclose(fc, ff, rtol=5e-4)
    assert capped.reconstruction.overall < 0.05
    assert min(capped.selected.onset) < 30  # onsets are the columns' own, not the truncation order
    # the modes that are as-built modes are found to 0.1 %
    near = [abs(truth - f).min() / f for f in fc]
    assert sum(e < 1e-3 for e in near) >= 15


def test_cap_with_two_references_no_crash():
    """The reviewer's seed2_ref2 (8 modes, 2 references, 2 % noise, 0-1000 Hz): the automatic fit used to
    raise "no cluster passes ... raise the maximum order"; now it gives the 8 true modes."""
    frf, fn, _z = make(2, n_ref=2, noise=0.02)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", EmacorrWarning)
        r = fit(frf, band_hz=(0, 1000))
    spur, miss = match(r.modes.frequency_hz, fn, (0, 1000))
    assert not spur and not miss
