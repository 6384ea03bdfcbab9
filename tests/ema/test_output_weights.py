"""Outside review (HIGH 3): FRFs of different magnitude (one output x10: a driving point, a record in g
among m/s^2) gave floods of spurious modes.  The poles are now estimated with each output weighted by
the inverse of its RMS over the fitted band with ``output_weights=True`` (``--weight-outputs``;
emacorr/ema/weighting.py; Peeters et al. 2004, PolyMAX), the residues fitted to the data as given.  (Off
by default: it moves the housing test's close 2704-2915 Hz columns; the default fit's floods of spurious
modes came from the order over-raising, fixed in emacorr/ema/order.py and fit.py.)

Truth: the poles of seeded random M, C, K systems (tests/ema/_random_mck.py) and the unscaled fit.
"""

from __future__ import annotations

import warnings
from dataclasses import replace

import numpy as np
import pytest
from _random_mck import make, match

from emacorr.ema import fit
from emacorr.errors import EmacorrWarning


def _fit(frf, **kw):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", EmacorrWarning)
        return fit(frf, band_hz=(50, 900), output_weights=True, **kw)


@pytest.mark.parametrize("seed,n_ref", [(8, 2), (5, 1), (9, 2)])
def test_scaled_output_gives_the_same_modes(seed, n_ref):
    """Output 1 scaled by 10, 0.1 and 9.80665 (a record in g): the same poles as the unscaled set (to
    1e-6), the true modes only (before: seed 8 with two references x10 gave a spurious 887.5 Hz mode;
    the reviewer's earlier runs 13-24 spurious modes), and output 1's shapes scaled by the factor."""
    frf, fn, _z = make(seed, n_ref=n_ref, noise=0.01)
    ref = _fit(frf)
    spur, miss = match(ref.modes.frequency_hz, fn, (50, 900))
    assert not spur and not miss
    for sc in (10.0, 0.1, 9.80665):
        d = np.array(frf.data)
        d[1] *= sc
        r = _fit(replace(frf, data=d))
        assert len(r.modes) == len(ref.modes), sc
        np.testing.assert_allclose(r.modes.poles, ref.modes.poles, rtol=1e-6)
        ratio = np.asarray(r.modes.shapes)[1] / np.asarray(ref.modes.shapes)[1]
        np.testing.assert_allclose(np.abs(ratio), sc, rtol=1e-3)


def test_default_fit_scaled_output_no_flood():
    """The reviewer's scale.py cases with the default options (no output weighting): no spurious or missing
    mode for one output x10 / x0.1 (before the order-plan fix: 13-24 spurious modes, crashes with two
    references)."""
    for seed, n_ref in ((5, 1), (6, 2), (9, 1), (11, 2)):
        frf, fn, _z = make(seed, n_ref=n_ref, noise=0.01)
        for sc in (10.0, 0.1):
            d = np.array(frf.data)
            d[1] *= sc
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", EmacorrWarning)
                r = fit(replace(frf, data=d), band_hz=(50, 900))
            spur, miss = match(r.modes.frequency_hz, fn, (50, 900), tol=0.005)
            assert not spur and not miss, (seed, n_ref, sc, spur, miss)


def test_cli_weight_outputs(tmp_path, capsys):
    """``emacorr fit --weight-outputs`` on the reviewer's mixed-unit file (one record in g): the 8 true modes."""
    import json
    from pathlib import Path

    from emacorr.cli import main
    from emacorr.io import write

    frf, fn, _z = make(5, n_ref=1, noise=0.01)
    d = np.array(frf.data)
    d[1] /= 9.80665
    p = Path(tmp_path) / "mix.uff"
    write(p, frf=replace(frf, data=d))
    capsys.readouterr()
    assert main(["fit", str(p), "--band", "50", "900", "--weight-outputs", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    spur, miss = match([m["frequency_hz"] for m in out["modes"]], fn, (50, 900))
    assert not spur and not miss
