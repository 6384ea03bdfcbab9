"""Optimal mode pairing."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from emacorr.correlate.mac import mac
from emacorr.correlate.pairing import pair_modes
from emacorr.errors import DimensionError, ParameterError


def _sets(seed, n_dof, nt, nf):
    rng = np.random.default_rng(seed)
    fe = rng.standard_normal((n_dof, nf))
    k = min(nt, nf)
    src = rng.permutation(nf)[:k]
    test = fe[:, src] + 0.3 * rng.standard_normal((n_dof, k))
    if nt > k:
        test = np.c_[test, rng.standard_normal((n_dof, nt - k))]
    return test, fe, rng.uniform(100, 3000, nt), rng.uniform(100, 3000, nf)


@settings(max_examples=40, derandomize=True, deadline=None)
@given(st.integers(0, 2**32 - 1), st.integers(6, 40), st.integers(1, 8), st.integers(1, 8), st.floats(0.0, 0.9))
def test_pairing_permutation_invariant(seed, n_dof, nt, nf, min_mac):
    """Property: permuting either mode set permutes the pairing and nothing else."""
    test, fe, th, fh = _sets(seed, n_dof, nt, nf)
    base = pair_modes(mac(test, fe), th, fh, min_mac=min_mac)
    rng = np.random.default_rng(seed + 1)
    pt, pf = rng.permutation(nt), rng.permutation(nf)
    perm = pair_modes(mac(test[:, pt], fe[:, pf]), th[pt], fh[pf], min_mac=min_mac)
    back = {(int(pt[i]), int(pf[j])) for i, j in zip(perm.test_index, perm.fe_index)}
    assert back == base.as_set()
    assert sorted(pt[perm.unpaired_test].tolist()) == base.unpaired_test.tolist()
    assert sorted(pf[perm.unpaired_fe].tolist()) == base.unpaired_fe.tolist()
    assert np.all(base.mac >= min_mac)


def test_pairing_known_answer_and_optimality():
    """Hand-built MAC matrix where the greedy choice (row 0 -> col 0, MAC 0.9) is not optimal:
    the assignment maximising the sum is 0->1, 1->0 (0.85 + 0.8 = 1.65 > 0.9 + 0.1)."""
    m = np.array([[0.9, 0.85, 0.0], [0.8, 0.1, 0.0]])
    # MAC alone (freq_weight 0): the total-MAC optimum
    p = pair_modes(m, [100, 200], [110, 190, 500], min_mac=0.6, freq_weight=0.0)
    assert p.as_set() == {(0, 1), (1, 0)}
    assert p.unpaired_fe.tolist() == [2]
    np.testing.assert_allclose(p.diff_pct, [(190 - 100) / 100 * 100, (110 - 200) / 200 * 100])
    # the default score MAC - |df|/f: 0->1 and 1->0 are 90 % and 45 % apart in frequency and score
    # (0.85 - 0.90) + (0.80 - 0.45) = 0.30 against 0.9 - 0.1 = 0.80 for 0->0 alone (1->1 is below min_mac)
    q = pair_modes(m, [100, 200], [110, 190, 500], min_mac=0.6)
    assert q.as_set() == {(0, 0)} and q.unpaired_test.tolist() == [1]


def test_frequency_weighted_score_and_ambiguous_pairs():
    """Issue #13's case: test 1484 Hz against FE 1515 Hz (2.1 %, MAC 0.8748) and FE 1590 Hz (7.1 %,
    MAC 0.8815).  MAC alone takes 1590 Hz; the score MAC - |df|/f (0.8538 against 0.8105) takes
    1515 Hz; either way the pair is listed as ambiguous (the MACs differ by 0.0067 < 0.02), with both
    candidates, and the warning of correlate names both.  Break-even weight 0.0067 / 0.05 = 0.134."""
    m = np.array([[0.8748, 0.8815]])
    th, fh = [1484.1], [1515.2, 1589.8]
    mac_only = pair_modes(m, th, fh, freq_weight=0.0)
    assert mac_only.as_set() == {(0, 1)}
    p = pair_modes(m, th, fh)
    assert p.as_set() == {(0, 0)}
    assert pair_modes(m, th, fh, freq_weight=0.14).as_set() == {(0, 0)}
    assert pair_modes(m, th, fh, freq_weight=0.13).as_set() == {(0, 1)}
    (a,) = p.ambiguous
    assert (a.test_index, a.fe_index, a.other_fe, a.other_test) == (0, 0, 1, -1)
    assert a.score == pytest.approx(0.8748 - (1515.2 - 1484.1) / 1484.1)
    assert a.other_score == pytest.approx(0.8815 - (1589.8 - 1484.1) / 1484.1)
    text = a.describe(np.array(th), np.array(fh))
    assert "FE 1 (1515.2 Hz): MAC 0.8748, +2.1 %" in text and "FE 2 (1589.8 Hz): MAC 0.8815, +7.1 %" in text
    # MAC alone with a margin below the MAC difference: not ambiguous (with the frequency in the score
    # the pair loses MAC to its competitor, which is always listed); a second test mode competing
    # for one FE mode is
    assert pair_modes(m, th, fh, freq_weight=0.0, ambiguity_margin=0.005).ambiguous == ()
    assert len(pair_modes(m, th, fh, ambiguity_margin=0.005).ambiguous) == 1
    two = pair_modes(np.array([[0.9, 0.0], [0.89, 0.3]]), [1000.0, 1010.0], [1005.0, 2000.0])
    assert [(a.test_index, a.fe_index, a.other_test) for a in two.ambiguous] == [(0, 0, 1)]
    with pytest.raises(ParameterError, match="freq_weight"):
        pair_modes(m, th, fh, freq_weight=-1.0)


def test_min_mac_and_frequency_window():
    """min_mac drops weak pairs; a 5 % window forbids a strong pair 20 % apart in frequency,
    and the forbidden pair does not block the allowed one."""
    m = np.array([[0.95, 0.7], [0.5, 0.4]])
    p = pair_modes(m, [1000.0, 2000.0], [1200.0, 1010.0], min_mac=0.6)
    assert p.as_set() == {(0, 0)} and p.unpaired_test.tolist() == [1]
    q = pair_modes(m, [1000.0, 2000.0], [1200.0, 1010.0], min_mac=0.6, freq_window_pct=5.0)
    assert q.as_set() == {(0, 1)}
    assert q.unpaired_fe.tolist() == [0]


def test_pairing_errors():
    """Clear errors for NaN, wrong sizes and bad parameters."""
    with pytest.raises(ParameterError, match="NaN"):
        pair_modes(np.array([[np.nan]]))
    with pytest.raises(DimensionError, match="frequencies"):
        pair_modes(np.ones((2, 2)), [1.0], [1.0, 2.0])
    with pytest.raises(ParameterError, match="min_mac"):
        pair_modes(np.ones((2, 2)), min_mac=1.5)
    with pytest.raises(ParameterError, match="needs test_hz"):
        pair_modes(np.ones((2, 2)), freq_window_pct=5)
