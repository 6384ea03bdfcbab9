"""Outside review (HIGH 2): the automatic order plan over-raised on clean data.  The CMIF count took the
noise ripple for modes (17-39 peaks for 8 modes), and late columns of noise poles triggered both 1.6x
raises to 230-240 orders, giving spurious modes or crashes where ``max_order=60`` gave the true modes.

Truth: the poles of seeded random M, C, K systems (tests/ema/_random_mck.py: 8 modes, 5 responses,
2 % noise).
"""

from __future__ import annotations

import warnings

import pytest
from _random_mck import make, match

from emacorr.ema import fit
from emacorr.ema.order import count_cmif_peaks
from emacorr.errors import EmacorrWarning


@pytest.mark.parametrize("n_ref", [1, 2])
def test_cmif_count_is_near_the_mode_count(n_ref):
    """8 modes: 6-11 counted (before: 17-39)."""
    for seed in (0, 2, 3, 4, 7, 10):
        frf, _fn, _z = make(seed, n_ref=n_ref, noise=0.02)
        n, _ = count_cmif_peaks(frf.band(0, 1200))
        assert 6 <= n <= 11, (seed, n)


@pytest.mark.parametrize("seed,n_ref", [(2, 2), (4, 1), (10, 1), (4, 2)])
def test_automatic_orders_give_no_spurious_mode(seed, n_ref):
    """The reviewer's failing cases: seed 4 / 10 with one reference gave a spurious mode (809.9, 637.5 Hz)
    at 240 / 130 orders, seed 2 with two references 231 orders; now no spurious and no missing mode,
    at a plan below 100 orders."""
    frf, fn, _z = make(seed, n_ref=n_ref, noise=0.02)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", EmacorrWarning)
        r = fit(frf, band_hz=(0, 1000))
    spur, miss = match(r.modes.frequency_hz, fn, (0, 1000))
    assert not spur and not miss
    assert r.order_plan.max_order < 100
