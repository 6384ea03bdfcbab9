"""Issue #10: the same modes whatever band a user picks, with the default (automatic) model order.

For every band of a list a user might pick (narrow, wide, edges cutting near a mode, starting at
0 Hz), ``fit`` without ``max_order`` must return every mode that lies at least three half-power
bandwidths (``3 * 2 zeta f``) inside the band, within 0.1 % in frequency and MAC >= 0.99 of the
truth (and so of one another), with an FRF reconstruction error <= 0.15.

Oracles: the exact modes of synthetic M, C, K systems (state-space eigenproblem, while the FRFs
come from a direct solve of the dynamic stiffness: no shared code path); for the virtual housing
test the as-built modes in measurements/data/housing_asbuilt_modes.uff (the FE model the FRFs were
made from, housing_test_info.json); for the real plate the published peaks of
tests/data/PROVENANCE.md (128, 212, 269, 350, 456 Hz, read off a plot: 3 %).
"""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import pytest

import emacorr
import emacorr.io
from emacorr.ema import fit
from emacorr.ema.quality import mac
from emacorr.ema.synthetic import add_complex_noise, mck_frf, mck_modes, mck_system

ROOT = Path(__file__).resolve().parents[2]

#: bands of the synthetic system of conftest.py (modes 120 .. 870 Hz, a pair 0.4 % apart at 250 Hz):
#: from 0 Hz, narrow, edges 6 Hz from the 120 Hz mode and 15 Hz from the 560 Hz one, wide
SYN_BANDS = [(0.0, 1000.0), (200.0, 450.0), (126.0, 575.0), (300.0, 1000.0), (150.0, 690.0)]


def _inside(truth, band, n_bw=3.0):
    lo, hi = band
    f, z = truth.frequency_hz, truth.damping_ratio
    return np.flatnonzero((f - n_bw * 2 * z * f >= lo) & (f + n_bw * 2 * z * f <= hi))


def _check(r, truth, band, *, skip=(), f_tol=1e-3, mac_min=0.99):
    """Every true mode well inside ``band`` (but ``skip``) identified; returns {truth index: (f, shape)}."""
    assert r.order_plan.source == "auto"
    assert r.reconstruction.overall <= 0.15, (band, r.reconstruction.overall)
    m = r.modes
    out = {}
    for k in _inside(truth, band):
        if k in skip:
            continue
        assert len(m), f"{band}: no mode"
        j = int(np.argmin(np.abs(m.frequency_hz - truth.frequency_hz[k])))
        ft = truth.frequency_hz[k]
        assert abs(m.frequency_hz[j] - ft) <= f_tol * ft, (band, ft, np.round(m.frequency_hz, 2))
        if mac_min is not None:
            assert mac(truth.shapes[:, [k]], m.shapes[:, [j]])[0, 0] >= mac_min, (band, ft)
        out[int(k)] = (m.frequency_hz[j], m.shapes[:, j])
    return out


def _same_across_bands(found, f_tol=1e-3, mac_min=0.99):
    """The modes found in several bands agree with one another (frequency and MAC)."""
    by_mode: dict[int, list] = {}
    for per_band in found:
        for k, v in per_band.items():
            by_mode.setdefault(k, []).append(v)
    for k, vs in by_mode.items():
        f = np.array([v[0] for v in vs])
        assert (f.max() - f.min()) <= f_tol * f.min(), (k, f)
        for a in vs[1:]:
            assert mac(vs[0][1][:, None], a[1][:, None])[0, 0] >= mac_min, k


@pytest.fixture(scope="module")
def noisy(mck):
    """2 % noise on every second response of the conftest system (52 of 104: half the cost)."""
    frf = add_complex_noise(mck["frf"], 0.02, seed=3)
    frf = frf.select(responses=frf.responses[::2])
    return frf, mck["truth"].at(frf.responses)


def test_synthetic_two_references_every_band(noisy):
    """2 references, 2 % complex noise: all five bands give the true modes (the 0.4 % pair included)."""
    frf, truth = noisy
    found = [_check(fit(frf, band_hz=b), truth, b) for b in SYN_BANDS]
    assert sum(len(x) for x in found) >= 30
    _same_across_bands(found)


def test_synthetic_one_reference_every_band(noisy):
    """1 reference, 2 % noise: the same, except the pair 0.4 % apart (a fifth of its half-power
    bandwidth): one reference cannot split it under 2 % noise to these tolerances (measured 0.3 %,
    MAC 0.4), so it is left out of the comparison."""
    frf, truth = noisy
    frf = frf.select(references=frf.references[[0]])
    pair = {2, 3}
    found = [_check(fit(frf, band_hz=b), truth, b, skip=pair) for b in SYN_BANDS]
    _same_across_bands(found)


def _random_system(seed: int):
    """A seeded random system: 7 modes in 80..900 Hz at least 6 % apart, 1.5 % damping, 2 dashpots."""
    rng = np.random.default_rng(seed)
    while True:
        f = np.sort(rng.uniform(80.0, 900.0, 7))
        if np.all(np.diff(f) / f[:-1] > 0.06):
            break
    system = mck_system(f, n_dof=30, damping_ratio=0.015, dashpots=2, dashpot_ratio=0.02, seed=seed + 1)
    truth = mck_modes(system).band(0.0, 1000.0)
    ref = int(np.argmax(np.abs(np.asarray(truth.shapes)).min(axis=1)))  # a DOF every mode moves
    frf = mck_frf(system, np.arange(0.0, 1000.25, 0.5), [ref], kind="accelerance")
    return add_complex_noise(frf, 0.02, seed=seed + 2), truth


@pytest.mark.parametrize("seed", [2026])
def test_random_system_modes_not_told(seed):
    """A random M, C, K system the code was never tuned on: in a wide band from 0 Hz and a band
    cutting into the range, exactly the true modes well inside each band, nothing else."""
    frf, truth = _random_system(seed)
    found = []
    for band in [(0.0, 1000.0), (truth.frequency_hz[1] * 0.9, truth.frequency_hz[5] * 1.08)]:
        r = fit(frf, band_hz=band)
        found.append(_check(r, truth, band))
        lo, hi = band
        z = 0.015
        core = r.modes.frequency_hz[(r.modes.frequency_hz >= lo * (1 + 6 * z)) & (r.modes.frequency_hz <= hi * (1 - 6 * z))]
        assert len(core) == len(_inside(truth, (lo * (1 + 6 * z), hi * (1 - 6 * z)), n_bw=0)), np.round(core, 2)
    _same_across_bands(found)


# --- the virtual housing test (measurements/data) -------------------------------------------------

#: the 13 well-separated modes the 90-order fit of 400-3000 Hz found before issue #10 (as-built Hz)
HOUSING_13 = [644.84, 999.78, 1081.28, 1242.26, 1286.07, 1484.08, 1745.87, 1858.25, 1997.36, 2123.84,
              2337.2, 2464.25, 2511.63]


@pytest.fixture(scope="module")
def housing():
    c = emacorr.io.read_many([ROOT / "measurements" / "data" / "housing_test_frf.uff"])
    truth = emacorr.read(ROOT / "measurements" / "data" / "housing_asbuilt_modes.uff").modes
    return c.frf, truth


@pytest.fixture(scope="module")
def housing_default(housing):
    """The default fit needs one warning only: the long stable columns it did not keep, which hold
    the as-built 2704.89, 2829.84 and 2914.78 Hz modes (housing_test_info.json; outside review:
    they were rejected silently)."""
    with warnings.catch_warnings(record=True) as w:
        warnings.simplefilter("always")
        r = fit(housing[0], band_hz=(400.0, 3000.0))
    msgs = [str(x.message) for x in w]
    assert len(msgs) == 1 and "not kept as modes" in msgs[0], msgs
    named = [float(t.split(" Hz")[0]) for t in msgs[0].split(": ", 1)[1].split(", ") if " Hz " in t]
    for ft in (2704.89, 2829.84, 2914.78):
        assert min(abs(x - ft) for x in named) <= 2e-3 * ft, (ft, named)
    return r


@pytest.mark.slow
def test_housing_default_options_find_the_13(housing, housing_default):
    """Default options, 400-3000 Hz: at least the 13 well-separated modes, each within 0.05 % of the
    as-built truth; the order was chosen from the data and is reported."""
    f = housing_default.modes.frequency_hz
    for ft in HOUSING_13:
        assert np.min(np.abs(f - ft)) <= 5e-4 * ft, (ft, np.round(f, 1))
    s = housing_default.summary()
    assert s["order_range"]["source"] == "auto" and s["order_range"]["max_order"] >= 60
    assert all(0 < m["confidence"] <= 1 for m in s["modes"])
    assert housing_default.reconstruction.overall <= 0.15


@pytest.mark.slow
def test_housing_same_modes_in_every_band(housing, housing_default):
    """Four more bands (from 0 Hz, a narrow low one, the upper part to the end of the data, one
    cutting between close modes): the 13 modes well inside each band agree with the 400-3000 Hz fit
    and the truth within 0.1 %, MAC >= 0.99 between bands."""
    frf, truth = housing
    t13 = truth.select([int(np.argmin(np.abs(truth.frequency_hz - x))) for x in HOUSING_13])
    found = [_check(housing_default, t13, (400.0, 3000.0), mac_min=None)]
    for band in [(0.0, 1200.0), (300.0, 1600.0), (1000.0, 2600.0), (1500.0, 3200.0)]:
        found.append(_check(fit(frf, band_hz=band), t13, band, mac_min=None))
    _same_across_bands(found)


# --- the real plate (one FRF, tests/data/mssp-image-tutorial) ----------------------------------------

PLATE_NOMINAL_HZ = [128, 212, 269, 350, 456]


@pytest.fixture(scope="module")
def plate_frf():
    from emacorr.ema.estimate import estimate_frf

    time = emacorr.read(ROOT / "tests" / "data" / "mssp-image-tutorial" / "view_0.hdf5").time
    return estimate_frf(time, inputs=["force"], outputs=["acc"], n_fft=12800, overlap=0.5, estimator="H1")


#: bands a user might pick on the plate: wide, edges 20-30 Hz from the outer modes, narrow, from 0 Hz
#: (where the sweep did not excite the plate: coherence 0.67 below 60 Hz) and one reaching past the sweep
PLATE_BANDS = [(80.0, 500.0), (100.0, 480.0), (120.0, 470.0), (90.0, 430.0), (200.0, 400.0), (0.0, 500.0),
               (140.0, 460.0), (110.0, 520.0)]
#: the range the sweep excited (coherence > 0.9 on 90 % of its lines, test_real_plate.py)
PLATE_EXCITED = (60.0, 520.0)


def test_plate_same_five_modes_in_every_band(plate_frf):
    """The five published modes in eight bands: every mode at least three half-power bandwidths
    inside a band is found in it within 3 % of the published peak, and the estimates of one mode
    agree within 0.1 % across the bands (the lightly damped 126 and 214 Hz and the 2.8-3.2 %
    damped 264, 348 and 452 Hz alike: the refined poles rest on the lines around each mode,
    :mod:`emacorr.ema.refine`).  Reconstruction error <= 0.15 in the bands inside the excited range."""
    found = {k: [] for k in range(5)}
    for band in PLATE_BANDS:
        r = fit(plate_frf, band_hz=band)
        assert r.order_plan.source == "auto"
        if PLATE_EXCITED[0] <= band[0] and band[1] <= PLATE_EXCITED[1]:
            assert r.reconstruction.overall <= 0.15, (band, r.reconstruction.overall)
        f, z = r.modes.frequency_hz, r.modes.damping_ratio
        for k, nominal in enumerate(PLATE_NOMINAL_HZ):
            j = int(np.argmin(np.abs(f - nominal))) if len(f) else None
            if j is None or abs(f[j] - nominal) > 0.03 * nominal:
                assert not (band[0] + 20 <= nominal <= band[1] - 20), (band, nominal, np.round(f, 1))
                continue
            if f[j] - 6 * z[j] * f[j] >= band[0] and f[j] + 6 * z[j] * f[j] <= band[1]:
                found[k].append(f[j])
    # (452 Hz, 3 % damped, is never three bandwidths inside a band that ends in the excited range)
    assert sum(len(v) >= 4 for v in found.values()) >= 4, found
    for k, fs in found.items():
        fs = np.array(fs)
        assert len(fs) < 2 or (fs.max() - fs.min()) <= 1e-3 * fs.min(), (PLATE_NOMINAL_HZ[k], fs)
