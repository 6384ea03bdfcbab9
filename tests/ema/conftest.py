"""Shared fixtures of the EMA tests: one synthetic M, C, K system with known modes."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

from emacorr.ema.synthetic import mck_frf, mck_modes, mck_system

sys.path.insert(0, str(Path(__file__).resolve().parent))  # the tests' helper _random_mck

#: prescribed undamped natural frequencies (Hz) of the in-band modes; 250 / 251.5 becomes the
#: 0.47 % close pair once the non-proportional dashpots act
IN_BAND_HZ = [120, 180, 250, 251.5, 330, 410, 480, 560, 640, 720, 800, 870]
BAND_HZ = (90.0, 1000.0)


@pytest.fixture(scope="session")
def mck():
    """104-DOF system: 12 modes in 90..1000 Hz, 92 modes at 7..17 kHz (out of band),
    1 % Rayleigh damping plus 3 discrete dashpots (non-proportional: complex modes)."""
    system = mck_system(IN_BAND_HZ, n_dof=104, damping_ratio=0.01, dashpots=3, dashpot_ratio=0.02, seed=1)
    truth_all = mck_modes(system)
    truth = truth_all.band(*BAND_HZ)
    # two references that excite every in-band mode (largest smallest |shape| component)
    refs = np.sort(np.argsort(np.abs(np.asarray(truth.shapes)).min(axis=1))[-2:])
    f = np.arange(0.0, 1000.0 + 0.25, 0.5)
    frf = mck_frf(system, f, refs, kind="accelerance")
    return {"system": system, "truth": truth, "truth_all": truth_all, "refs": refs, "frf": frf}
