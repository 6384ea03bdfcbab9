"""Pole selection fast paths (emacorr.ema.selection) against plain reference computations.

Oracles: scipy's fcluster on one average linkage of all poles of a segment (the dense condensed
distance), numpy.median, and the plain merge loop (every pair's distance recomputed after each
merge, candidates tested in full each time) written out below.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.cluster.hierarchy import fcluster, linkage

from emacorr.ema import selection as S


def _partition(groups):
    return sorted(tuple(sorted(int(x) for x in g)) for g in groups)


def _labels_to_groups(labels):
    return [np.flatnonzero(labels == v) for v in np.unique(labels)]


def _poles(seed, n_i=2, n_modes=12, n_orders=40, n_noise=150):
    """Frequency-sorted synthetic stable poles: columns of modes (frequency, damping and participation
    scattered a little per order, some pairs of columns close) plus scattered noise poles."""
    rng = np.random.default_rng(seed)
    f0 = np.sort(rng.uniform(100, 1000, n_modes))
    f0[1] = f0[0] * 1.003  # a close pair
    z0 = rng.uniform(0.005, 0.03, n_modes)
    l0 = rng.standard_normal((n_modes, n_i)) + 1j * rng.standard_normal((n_modes, n_i))
    f, z, l, o = [], [], [], []
    for m in range(n_modes):
        k = rng.integers(n_orders // 3, n_orders)
        f.append(f0[m] * (1 + 2e-4 * rng.standard_normal(k)))
        z.append(z0[m] * (1 + 0.1 * rng.standard_normal(k)))
        l.append(l0[m] + 0.05 * (rng.standard_normal((k, n_i)) + 1j * rng.standard_normal((k, n_i))))
        o.append(np.sort(rng.choice(np.arange(2, 2 * n_orders + 2, 2), k, replace=False)))
    f.append(rng.uniform(100, 1000, n_noise))
    z.append(rng.uniform(0.001, 0.2, n_noise))
    l.append(rng.standard_normal((n_noise, n_i)) + 1j * rng.standard_normal((n_noise, n_i)))
    o.append(rng.choice(np.arange(2, 2 * n_orders + 2, 2), n_noise))
    f, z, l, o = np.concatenate(f), np.concatenate(z), np.concatenate(l), np.concatenate(o)
    s = np.argsort(f, kind="stable")
    return f[s], z[s], l[s], o[s]


TOL = dict(freq_tol=0.002, damp_tol=1.0, vec_tol=0.05, bw_fraction=0.2)


@pytest.mark.parametrize("seed", range(4))
def test_component_clustering_equals_one_linkage_of_the_segment(seed):
    """Average linkage per connected component of the within-1 pair graph, cut at 1, gives the same
    clusters as one scipy linkage + fcluster of all poles with the dense condensed distance."""
    f, z, l, _o = _poles(seed)
    n = len(f)
    i, j = np.triu_indices(n, k=1)
    d = np.minimum(S._distance(f, z, l, TOL["freq_tol"], TOL["damp_tol"], TOL["vec_tol"], TOL["bw_fraction"]), 2.0)
    ref = fcluster(linkage(d, method="average"), t=1.0, criterion="distance")
    got = S._cluster_segment(f, z, l, TOL["freq_tol"], TOL["damp_tol"], TOL["vec_tol"], TOL["bw_fraction"])
    assert _partition(got) == _partition(_labels_to_groups(ref))
    assert sum(len(g) for g in got) == n
    # pairs beyond reach are farther than 1 (what the reach-limited pair list relies on)
    pi, pj, _ = S._pairs_within_reach(f, z, l, TOL["freq_tol"], TOL["damp_tol"], TOL["vec_tol"], TOL["bw_fraction"])
    within = np.zeros((n, n), bool)
    within[pi, pj] = True
    assert np.all(d[~within[i, j]] > 1)


@pytest.mark.parametrize("seed", range(5))
def test_flat_clusters_equal_fcluster(seed):
    """Pointer-jumping flat clusters of a linkage cut at t equal scipy's fcluster(criterion="distance")."""
    rng = np.random.default_rng(seed)
    x = np.concatenate([rng.normal(c, 0.3, (rng.integers(1, 30), 2)) for c in rng.uniform(0, 10, 8)])
    Z = linkage(x, method="average")
    for t in (0.0, 0.2, 1.0, 3.0, 100.0):
        assert _partition(_labels_to_groups(S._flat_clusters(Z, t))) == \
            _partition(_labels_to_groups(fcluster(Z, t, criterion="distance")))


def test_median_equals_numpy_median():
    rng = np.random.default_rng(0)
    for n in (1, 2, 3, 4, 7, 10, 31):
        x = rng.standard_normal(n)
        assert S._median(x) == float(np.median(x))


def _merge_reference(groups, f, z, l, o, freq_tol, vec_tol, bw_fraction, max_overlap=0.2):
    """The merge loop written plainly: all medians and distances recomputed after every merge."""
    big = [g for g in groups if len(g) >= 3]
    small = [g for g in groups if len(g) < 3]
    while len(big) >= 2:
        fm = np.array([np.median(f[g]) for g in big])
        zm = np.array([np.median(z[g]) for g in big])
        lm = np.array([l[g[np.argmin(np.abs(f[g] - np.median(f[g])))]] for g in big])
        d = S._distance(fm, zm, lm, freq_tol, None, vec_tol, bw_fraction)
        i, j = np.triu_indices(len(big), k=1)
        best = None
        for c in np.flatnonzero(d < 1)[np.argsort(d[d < 1], kind="stable")]:
            oa, ob = set(o[big[i[c]]].tolist()), set(o[big[j[c]]].tolist())
            if len(oa & ob) <= max_overlap * min(len(oa), len(ob)):
                best = (int(i[c]), int(j[c]))
                break
        if best is None:
            break
        a, b = best
        big[a] = np.concatenate([big[a], big[b]])
        del big[b]
    return big + small


@pytest.mark.parametrize("seed", range(4))
def test_merge_split_clusters_equals_the_plain_loop(seed):
    """The incremental merge (medians and distances updated for the merged cluster only, failed
    overlap tests remembered) joins the same clusters, in the same order, as the plain loop."""
    f, z, l, o = _poles(seed, n_noise=60)
    # clusters split by damping scatter: each mode's column cut into two halves by damping
    rng = np.random.default_rng(seed)
    labels = np.digitize(f, np.sort(rng.uniform(100, 1000, 40)))
    groups = []
    for g in _labels_to_groups(labels):
        zs = g[np.argsort(z[g], kind="stable")]
        groups += [np.sort(zs[: len(zs) // 2]), np.sort(zs[len(zs) // 2:])] if len(zs) >= 6 else [g]
    groups = [g for g in groups if len(g)]
    groups.sort(key=lambda g: int(g[0]))
    got = S._merge_split_clusters(groups, f, z, l, o, 0.002, 0.05, 0.2)
    ref = _merge_reference(groups, f, z, l, o, 0.002, 0.05, 0.2)
    assert [g.tolist() for g in got] == [g.tolist() for g in ref]
    assert len(got) < len(groups)  # something was merged


def test_group_stats_equal_the_per_group_values():
    """Medians of frequency and damping and the representative participation vector of many groups
    at once equal numpy.median per group and the first member nearest to the median frequency."""
    f, z, l, _o = _poles(2)
    rng = np.random.default_rng(1)
    perm = rng.permutation(len(f))
    groups = [np.sort(g) for g in np.array_split(perm, 37)] + [np.array([5]), np.array([7, 3])]
    groups[0] = np.concatenate([groups[0], groups[0][:2]])  # repeated values: ties in the median sort
    fm, zm, lm = S._group_stats(groups, f, z, l)
    for k, g in enumerate(groups):
        assert fm[k] == np.median(f[g]) and zm[k] == np.median(z[g])
        np.testing.assert_array_equal(lm[k], l[g[np.argmin(np.abs(f[g] - np.median(f[g])))]])
