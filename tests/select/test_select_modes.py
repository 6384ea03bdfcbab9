"""Reduced mode-set selection."""

import numpy as np
import pytest
import scipy.sparse as sp
from correlate.test_table2 import _facts_table2
from scipy.linalg import eigh

from emacorr import Dofs, ModeSet
from emacorr.correlate.pairing import pair_modes
from emacorr.errors import ParameterError
from emacorr.select import choose_modes, effective_mass, flexibility_fraction, select_modes


def paper_sets():
    """FE set: the paper's 8 analytical frequencies (FACTS.md Table 2, 2536 corrected) interleaved
    with 8 'non-dominant' FE modes; test set: the 8 experimental frequencies."""
    exp, fe_hz, _ = _facts_table2().T
    extra = fe_hz * 1.0 + 37.0
    all_fe = np.sort(np.r_[fe_hz, extra])
    idx = np.searchsorted(all_fe, fe_hz)
    rng = np.random.default_rng(0)
    phi = rng.standard_normal((40, 16))
    fe = ModeSet(all_fe, 0.0, phi, Dofs.grid(np.arange(1, 41), ["Z"]), scaling="unit_modal_mass")
    m = np.full((8, 16), 0.1)
    m[np.arange(8), idx] = 0.95
    return fe, pair_modes(m, exp, all_fe), idx


def test_paper_table2_selection_within_5_and_3_percent():
    """FACTS.md Table 2: all 8 paired modes lie within 5 % (largest |diff| 4.1 %), so all 8 are
    kept and the 8 unpaired FE modes dropped; at 3 % the -4.1 % (1006 Hz) and +3.04 % (1762 Hz)
    pairs go, leaving 6."""
    fe, pairing, idx = paper_sets()
    sel = choose_modes(fe, pairing)
    assert sel.fe_index.tolist() == idx.tolist()
    np.testing.assert_array_equal(sel.modes.frequency_hz, [658, 1006, 1762, 2051, 2336, 2536, 2752, 3012])
    assert sel.modes.scaling == "unit_modal_mass"
    np.testing.assert_array_equal(sel.modes.shapes, fe.shapes[:, idx])
    s3 = select_modes(fe, pairing, freq_tol_pct=3.0)
    np.testing.assert_array_equal(s3.frequency_hz, [658, 2051, 2336, 2536, 2752, 3012])
    t = sel.table()
    assert t["Difference (%)"].tolist() == [0.0, -4.1, 3.0, 2.6, 2.6, 0.0, 1.1, 1.7]
    with pytest.raises(ParameterError, match="no FE mode"):
        select_modes(fe, pairing, min_mac=0.99)
    # every FE mode left out has a reason: the 8 extra modes were never paired; at 3 % the two
    # pairs outside the tolerance say so with their difference
    assert [j for j, _, _ in sel.left_out] == sorted(set(range(16)) - set(idx.tolist()))
    assert all(r.startswith("not paired") for _, _, r in sel.left_out)
    why3 = {round(f): r for _, f, r in choose_modes(fe, pairing, freq_tol_pct=3.0).left_out}
    assert "4.1 % > 3 %" in why3[1006] and "3.0 % > 3 %" in why3[1762]


def test_flexibility_fraction_and_bearing_criterion():
    """Analytic 2-mode system: shares are phi^2/w^2 normalised; mode 2 (unpaired) carries 80 % of
    the flexibility at the 'bearing' DOF and is added by the bearing criterion."""
    dofs = Dofs.grid([1, 2], ["Z"])
    w = 2 * np.pi * np.array([100.0, 200.0])
    phi = np.array([[1.0, 4.0], [1.0, 0.0]])  # at DOF 1: 1/w1^2 vs 16/w2^2 = 4/w1^2 -> 20 % / 80 %
    fe = ModeSet(w / 2 / np.pi, 0.0, phi, dofs, scaling="unit_modal_mass")
    g = flexibility_fraction(fe, dofs[[0]])
    np.testing.assert_allclose(g, [[0.2, 0.8]])
    p = pair_modes(np.array([[0.99, 0.0]]), [101.0], [100.0, 200.0])
    assert choose_modes(fe, p).fe_index.tolist() == [0]
    sel = choose_modes(fe, p, bearing_dofs=dofs[[0]], min_flex_fraction=0.5)
    assert sel.fe_index.tolist() == [0, 1]
    assert "bearing DOF 1:+Z" in sel.reason[1]
    assert sel.to_dict()["selected"][1]["test_mode"] is None
    with pytest.raises(ParameterError, match="needs bearing_dofs"):
        choose_modes(fe, p, min_flex_fraction=0.5)


def test_effective_mass_sums_to_total_mass():
    """Known identity: over all modes of a model, the effective masses for a rigid translation
    sum to the total mass (here a 5-mass chain on a spring base, total 9.5 kg)."""
    ms = np.array([1.0, 2.0, 1.5, 3.0, 2.0])
    k = 1e6
    K = k * (2 * np.eye(5) - np.eye(5, k=1) - np.eye(5, k=-1))
    K[-1, -1] = k
    M = np.diag(ms)
    lam, phi = eigh(K, M)
    fe = ModeSet(np.sqrt(lam) / 2 / np.pi, 0.0, phi, Dofs.grid(np.arange(1, 6), ["X"]), scaling="unit_modal_mass")
    meff, total = effective_mass(fe, sp.csr_matrix(M), np.ones(5))
    assert total == pytest.approx(9.5)
    assert meff.sum() == pytest.approx(9.5, rel=1e-12)
    p = pair_modes(np.zeros((1, 5)), [1.0], fe.frequency_hz)  # nothing paired
    sel = choose_modes(fe, p, mass=M, influence=np.ones(5), min_effective_mass_fraction=0.05)
    assert sel.fe_index.tolist() == np.flatnonzero(meff / 9.5 >= 0.05).tolist()
    assert 0 in sel.fe_index  # the first chain mode carries most of the mass
