"""Pole selection from a stabilization diagram: automatic (clustering of stable columns) or manual.

Automatic selection (:func:`select_poles`) follows the multi-stage scheme of the automated
modal analysis literature (Reynders, Houbrechts & De Roeck 2012; Neu et al. 2017): hard
criteria on single poles, hierarchical clustering of the remaining poles of *all* orders into
columns, then criteria on whole columns.  Each criterion that removes a column is recorded with
the column (:class:`RejectedColumn`), so the output says why a stable column is not a mode.

1. **Poles**: those stable in frequency and vector against the previous order (``require="fv"``;
   with one reference "v" always holds), above ``f_min_hz``, inside the fitted band and damped
   at most twice the upper end of ``damping_range`` (more damped poles could only form columns
   the damping criterion rejects).  Clustering runs per frequency segment (splits no pair within
   the cluster distance can cross, :func:`_segments`): the same clusters, far fewer pairs.
2. **Clustering**: agglomerative, average linkage (``scipy.cluster.hierarchy``) on::

       d_ij = max(|f_i - f_j| / f_ij / max(freq_tol, bw_fraction * z_ij),
                  |z_i - z_j| / z_ij / damp_tol,  (1 - MAC(l_i, l_j)) / vec_tol)

   capped at 2 and cut at 1 (``f_ij``, ``z_ij`` pair means; pairs that cannot be within 1 are
   not computed and count as 2): two poles belong together only when they agree in
   frequency (to 0.2 % or a fifth of zeta, i.e. a tenth of the half-power bandwidth, whichever
   is larger), damping (loosely) and participation vector.  Clusters that damping scatter split
   (medians agree in frequency and participation, few shared orders: one mode gives one pole
   per order, two close modes appear at the same orders) are joined.
3. **Columns** (one cluster = one column; its *onset* is its lowest order) are rejected when

   * the median damping ratio lies outside ``damping_range`` (default 0.01 % .. 20 %:
     computational and noise poles are often heavily or barely damped);
   * the column is short: fewer than ``min_orders`` distinct orders (default
     ``max(4, min_length * number of solved orders)``, ``min_length`` 0.2);
   * it is intermittent: stable at fewer than ``min_fraction`` (default 0.5) of the solved
     orders from its onset up (a physical mode, once found, stays);
   * its damping wanders: fewer than ``min_stable`` (default 15 %) of its poles are stable in
     frequency, damping *and* vector (a noise pole keeps its frequency for a while, rarely its
     damping);
   * it duplicates a better supported column (same frequency and participation by the cluster
     distance without the damping term);
   * it is a shadow: it lies within 0.75 half-power bandwidths (``2 zeta f``) of a mode whose
     column is more than twice as long (a heavily damped peak that the model needs two poles
     for; two close physical modes have columns of comparable length).

   Columns of fewer than ``max(3, min_orders // 2)`` orders are noise: only their poles are
   counted (``n_noise_poles``), they are not listed.
4. Each column has a **confidence** (0..1) ``share * (0.5 + 0.5 s)``, ``share`` the fraction
   of orders from the onset at which the column is stable and ``s`` the fraction of its poles
   stable in frequency, damping and vector; a column below ``min_confidence`` (0.5: say a
   column stable at half the orders from its onset with no pole stable in damping) is rejected.
   Each kept column becomes one mode, represented by the member pole nearest to the column's
   median frequency and damping.

The band-edge (out-of-band) criterion and the mode-shape criterion (MPC) act in
:func:`emacorr.ema.fit`, which fits a band slightly wider than the one reported.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field

import numpy as np
from scipy.cluster.hierarchy import linkage
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components

from ..errors import EmacorrWarning, ParameterError, SolverError
from .stabilization import StabilizationResult, _vec_mac

__all__ = ["RejectedColumn", "SelectedPoles", "select_poles", "select_poles_at"]


@dataclass(frozen=True)
class RejectedColumn:
    """A column of stable poles that did not become a mode, and why.

    ``reason`` one of "damping", "short", "intermittent", "unstable", "low_confidence", "duplicate", "shadow", "out_of_band", "mpc", "weak";
    ``detail`` the same in words with the numbers that decided.
    """

    frequency_hz: float
    damping_ratio: float
    n_orders: int
    onset_order: int
    share: float
    reason: str
    detail: str

    def as_dict(self) -> dict:
        return {"frequency_hz": self.frequency_hz, "damping_ratio": self.damping_ratio, "n_orders": self.n_orders,
                "onset_order": self.onset_order, "share": self.share, "reason": self.reason, "detail": self.detail}


@dataclass(frozen=True, eq=False)
class SelectedPoles:
    """One pole per physical mode, sorted by frequency.

    ``pole`` rad/s (upper half plane), ``participation`` (n_i, n_m) unit-norm,
    ``support`` number of orders that found the mode, ``order`` the model
    order of the representative pole, ``spread_hz`` the standard deviation of
    the cluster's frequencies, ``onset`` the lowest order of the column,
    ``share`` the fraction of orders from the onset at which it is stable,
    ``confidence`` (0..1, see the module doc); ``rejected`` the columns left out.
    """

    pole: np.ndarray
    participation: np.ndarray
    support: np.ndarray
    order: np.ndarray
    spread_hz: np.ndarray
    onset: np.ndarray | None = None
    share: np.ndarray | None = None
    confidence: np.ndarray | None = None
    rejected: tuple = field(default=())
    n_noise_poles: int = 0
    min_orders: int | None = None  # the "short" threshold used (distinct orders clustered)

    def __len__(self) -> int:
        return len(self.pole)

    @property
    def frequency_hz(self) -> np.ndarray:
        return np.abs(self.pole) / (2 * np.pi)

    @property
    def damping_ratio(self) -> np.ndarray:
        return -self.pole.real / np.abs(self.pole)

    def take(self, idx, extra_rejected=()) -> SelectedPoles:
        """The modes at ``idx`` (with their per-mode arrays); ``extra_rejected`` appended."""
        idx = np.asarray(idx, dtype=int)

        def sub(a):
            return None if a is None else np.asarray(a)[idx]

        return SelectedPoles(pole=self.pole[idx], participation=self.participation[:, idx], support=self.support[idx],
                             order=self.order[idx], spread_hz=self.spread_hz[idx], onset=sub(self.onset),
                             share=sub(self.share), confidence=sub(self.confidence),
                             rejected=tuple(self.rejected) + tuple(extra_rejected), n_noise_poles=self.n_noise_poles,
                             min_orders=self.min_orders)


def _distance(f, z, l, freq_tol, damp_tol, vec_tol, bw_fraction, pairs=None):
    """Condensed pairwise distance (vectorised); or the distance of the index ``pairs`` (i, j) only."""
    i, j = np.triu_indices(len(f), k=1) if pairs is None else pairs
    zm = 0.5 * (np.abs(z[i]) + np.abs(z[j]))
    tol = np.maximum(freq_tol, bw_fraction * zm)
    df = np.abs(f[i] - f[j]) / (0.5 * (f[i] + f[j])) / tol
    if damp_tol is None:
        d = df
    else:
        dz = np.abs(z[i] - z[j]) / np.where(zm > 0, zm, 1.0) / damp_tol
        d = np.maximum(df, dz)
    if l.shape[1] > 1:
        dv = (1 - _vec_mac(l[i], l[j])) / vec_tol
        d = np.maximum(d, dv)
    return d


def _median(x: np.ndarray) -> float:
    """np.median of a 1-D array (the same value: the middle element, or the mean of the two), without
    its overhead (selection takes thousands of medians of small arrays)."""
    s = np.sort(x)
    h = len(s) // 2
    return float(s[h]) if len(s) % 2 else float((s[h - 1] + s[h]) / 2)


def _group_layout(groups):
    """(label, members concatenated, start, size) of a list of index arrays."""
    size = np.array([len(g) for g in groups], dtype=np.int64)
    start = np.cumsum(size) - size
    return np.repeat(np.arange(len(groups)), size), np.concatenate(groups), start, size


def _group_medians(lab, x, start, size):
    """Per group the median of ``x`` (values already gathered in group order, labels ``lab``):
    the values :func:`_median` gives, for all groups at once."""
    xs = x[np.lexsort((x, lab))]
    h = start + size // 2
    return np.where(size % 2 == 1, xs[h], (xs[h - 1] + xs[h]) / 2)


def _group_stats(groups, f, z, l):
    """Median frequency and damping of each group and the participation vector of its member
    nearest to the median frequency (the first such member), as in ``stats`` of
    :func:`_merge_split_clusters`, for all groups at once."""
    lab, mem, start, size = _group_layout(groups)
    fg = f[mem]
    fm = _group_medians(lab, fg, start, size)
    zm = _group_medians(lab, z[mem], start, size)
    pos = np.arange(len(mem)) - np.repeat(start, size)
    first = np.lexsort((pos, np.abs(fg - fm[lab]), lab))[start]
    return fm, zm, l[mem[first]]


def _merge_split_clusters(groups, f, z, l, o, freq_tol, vec_tol, bw_fraction, max_overlap=0.2):
    """Join clusters of one mode that damping scatter split apart (see the module doc).

    Repeatedly joins the closest pair of clusters (of three or more poles; by the distance of their
    medians, below 1) whose orders overlap little.  The medians and the distances of each cluster
    are computed once and updated for the merged cluster only; a pair whose overlap was too large
    stays so until one of the two changes.
    """
    groups = list(groups)
    big = [g for g in groups if len(g) >= 3]  # pairs and single poles are noise: never a column
    small = [g for g in groups if len(g) < 3]
    n = len(big)
    if n < 2:
        return big + small

    def stats(g):
        fm = _median(f[g])
        return fm, _median(z[g]), l[g[np.argmin(np.abs(f[g] - fm))]]

    fm, zm, lm = _group_stats(big, f, z, l)
    orders = [set(o[g].tolist()) for g in big]
    # D[a, b] (a < b, slots of ``big``; a merged cluster keeps the lower slot, the other is dead):
    # the distance, inf below the diagonal and for dead slots
    D = np.full((n, n), np.inf)
    iu, ju = np.triu_indices(n, k=1)
    D[iu, ju] = _distance(fm, zm, lm, freq_tol, None, vec_tol, bw_fraction)
    # candidates: D < 1 and not found to overlap too much (both clusters unchanged since the test)
    cand = D < 1
    alive = np.ones(n, bool)
    while True:
        ci, cj = np.divmod(np.flatnonzero(cand), n)  # row-major: the condensed (i, j) order
        best = None
        for c in np.argsort(D[ci, cj], kind="stable"):
            a, b = int(ci[c]), int(cj[c])
            oa, ob = orders[a], orders[b]
            if len(oa & ob) <= max_overlap * min(len(oa), len(ob)):
                best = (a, b)
                break
            cand[a, b] = False
        if best is None:
            break
        a, b = best
        big[a] = np.concatenate([big[a], big[b]])
        orders[a] = orders[a] | orders[b]
        fm[a], zm[a], lm[a] = stats(big[a])
        alive[b] = False
        for X, v in ((D, np.inf), (cand, False)):
            X[b, :] = v
            X[:, b] = v
        others = np.flatnonzero(alive)
        lo, hi = others[others < a], others[others > a]
        pi = np.concatenate([lo, np.full(len(hi), a)])
        pj = np.concatenate([np.full(len(lo), a), hi])
        D[pi, pj] = _distance(fm, zm, lm, freq_tol, None, vec_tol, bw_fraction, pairs=(pi, pj))
        cand[pi, pj] = D[pi, pj] < 1
    return [g for g, k in zip(big, alive) if k] + small


def _reach_factor(z, freq_tol, bw_fraction, damp_tol):
    """Per pole (frequency-sorted): the factor beyond which no higher pole is within 1 of it."""
    zs = np.abs(z)
    if damp_tol is not None and damp_tol < 2:
        c = (1 + damp_tol / 2) / (1 - damp_tol / 2)
        zpair = 0.5 * (1 + c) * zs
    else:
        zpair = 0.5 * (zs + (float(np.max(zs)) if len(zs) else 0.0))
    t = np.minimum(np.maximum(freq_tol, bw_fraction * zpair), 1.9)
    return (1 + t / 2) / (1 - t / 2) * (1 + 1e-12)


def _pairs_within_reach(f, z, l, freq_tol, damp_tol, vec_tol, bw_fraction):
    """(i, j, d) of the pairs i < j of frequency-sorted poles within reach (:func:`_reach_factor`),
    d their distance capped at 2; every other pair is farther than 1."""
    n = len(f)
    reach = f * _reach_factor(z, freq_tol, bw_fraction, damp_tol)
    last = np.searchsorted(f, reach, side="right") - 1  # highest j that may be within 1 of i
    cnt = np.maximum(last - np.arange(n), 0)
    i = np.repeat(np.arange(n), cnt)
    start = np.cumsum(cnt) - cnt
    j = i + 1 + (np.arange(len(i)) - np.repeat(start, cnt))
    d = np.minimum(_distance(f, z, l, freq_tol, damp_tol, vec_tol, bw_fraction, pairs=(i, j)), 2.0) if len(i) \
        else np.zeros(0)
    return i, j, d


def _condensed(n, i, j, d):
    """Condensed distance vector of ``n`` points: ``d`` at the pairs (i, j), i < j; 2 elsewhere."""
    out = np.full(n * (n - 1) // 2, 2.0)
    out[n * i - i * (i + 1) // 2 + (j - i - 1)] = d
    return out


def _flat_clusters(Z: np.ndarray, t: float) -> np.ndarray:
    """Flat cluster labels of a monotone linkage ``Z`` cut at height ``t``: the leaves joined by merges
    of height <= t (``fcluster(Z, t, criterion="distance")`` up to the label numbers).

    Each leaf is labelled by its highest ancestor of height <= t, found by pointer jumping.
    """
    n = len(Z) + 1
    up = np.arange(2 * n - 1)
    k = np.flatnonzero(Z[:, 2] <= t)
    ch = Z[k, :2].astype(np.int64)
    up[ch[:, 0]] = n + k  # merge k forms node n + k
    up[ch[:, 1]] = n + k
    while True:
        nxt = up[up]
        if np.array_equal(nxt, up):
            return up[:n]
        up = nxt


def _cluster_segment(f, z, l, freq_tol, damp_tol, vec_tol, bw_fraction):
    """Average-linkage clusters (cut at 1) of frequency-sorted poles, as lists of indices.

    Clustered per connected component of the graph of pairs within distance 1: a merge across two
    components joins clusters all of whose pairs are farther than 1, at an average distance above the
    cut, so the flat clusters are those of one linkage of all the poles (with far fewer pairs).
    """
    n = len(f)
    i, j, d = _pairs_within_reach(f, z, l, freq_tol, damp_tol, vec_tol, bw_fraction)
    near = d <= 1
    graph = coo_matrix((np.ones(int(near.sum())), (i[near], j[near])), shape=(n, n))
    _n_comp, comp = connected_components(graph, directed=False)
    srt = np.argsort(comp, kind="stable")
    first = np.flatnonzero(np.diff(comp[srt])) + 1
    size = np.diff(np.concatenate([[0], first, [n]]))
    loc = np.empty(n, np.int64)  # index of each pole within its component
    loc[srt] = np.arange(n) - np.repeat(np.concatenate([[0], first]), size)
    same = comp[i] == comp[j]
    ps = np.argsort(comp[i[same]], kind="stable")
    pi, pj, pd = i[same][ps], j[same][ps], d[same][ps]
    pc = comp[pi]
    out = []
    for mem in np.split(srt, first):
        if len(mem) < 3:  # one pole, or a pair within 1 (joined: its distance is at most the cut)
            out.append(mem)
            continue
        a, b = np.searchsorted(pc, comp[mem[0]], side="left"), np.searchsorted(pc, comp[mem[0]], side="right")
        if b - a == len(mem) * (len(mem) - 1) // 2 and np.all(pd[a:b] <= 1):
            out.append(mem)  # every pair within 1: every average is, one cluster
            continue
        dc = _condensed(len(mem), loc[pi[a:b]], loc[pj[a:b]], pd[a:b])
        labels = _flat_clusters(linkage(dc, method="average"), 1.0)
        ls = np.argsort(labels, kind="stable")
        out += [mem[g] for g in np.split(ls, np.flatnonzero(np.diff(labels[ls])) + 1)]
    return out


def _segments(f, z, freq_tol, bw_fraction, damp_tol):
    """Split the frequency-sorted poles where no pair across the split can be closer than 1 in the
    cluster distance: average linkage never joins across such a split, so clustering the segments
    one by one gives the same clusters as clustering all poles at once.

    A pair (i, j) with f_i <= f_j is within 1 only if its damping ratios agree to ``damp_tol``,
    i.e. z_j <= c z_i with c = (1 + damp_tol / 2) / (1 - damp_tol / 2), so its frequency tolerance
    is at most T_i = max(freq_tol, bw_fraction (1 + c) z_i / 2), and f_j <= f_i (1 + T_i/2) / (1 - T_i/2).
    """
    srt = np.argsort(f, kind="stable")
    fs = f[srt]
    reach = np.maximum.accumulate(fs * _reach_factor(z[srt], freq_tol, bw_fraction, damp_tol))
    cut = np.flatnonzero(fs[1:] > reach[:-1]) + 1
    return np.split(srt, cut)


def select_poles(
    stab: StabilizationResult,
    *,
    freq_tol: float = 0.002,
    bw_fraction: float = 0.2,
    damp_tol: float = 1.0,
    vec_tol: float = 0.05,
    require: str = "fv",
    min_orders: int | None = None,
    min_fraction: float = 0.5,
    min_length: float = 0.2,
    damping_range: tuple[float, float] = (1e-4, 0.2),
    min_stable: float = 0.15,
    min_confidence: float = 0.5,
    shadow_bw: float = 0.75,
    shadow_support: float = 0.5,
    f_min_hz: float = 1e-3,
    max_poles: int = 6000,
) -> SelectedPoles:
    """Cluster the stable poles of all orders into columns; one pole per physical mode.

    Parameters
    ----------
    freq_tol, bw_fraction, damp_tol, vec_tol : cluster tolerances (fractions), see module doc.
    require : which stability flags a pole needs to be clustered: letters of
        "f" (frequency), "d" (damping), "v" (vector); default "fv".
    min_orders : minimum number of distinct orders of a column; default
        ``max(4, min_length * number of solved orders)``.
    min_fraction : minimum share of the solved orders from a column's onset at which it is stable.
    damping_range : (lowest, highest) median damping ratio of a mode.
    min_stable : minimum fraction of a column's poles stable in frequency, damping and vector.
    min_confidence : minimum confidence of a mode (see the module doc).
    shadow_bw, shadow_support : a column closer than ``shadow_bw`` half-power bandwidths to a
        mode with more than 1 / ``shadow_support`` times its orders is that mode's shadow.
    f_min_hz : poles below this (and 0 Hz) are never selected.
    max_poles : at most this many stable poles are clustered: beyond it only every k-th solved order
        (the top one kept; the smallest k that fits) is clustered, and the column criteria (``min_orders``
        default, share, onset) count over those orders, so the modes do not depend on the cap.

    Raises :class:`SolverError` when there is no stable pole or no column passes.
    """
    orders_all = np.unique(stab.order)
    n_orders = n_solved = len(orders_all)
    min_orders_given = min_orders
    if min_orders is None:
        min_orders = max(4, int(np.ceil(min_length * n_orders)))
    if not (0 < min_fraction <= 1):
        raise ParameterError(f"select_poles min_fraction: expected a fraction in (0, 1], found {min_fraction}")
    flags = {"f": stab.stable_f, "d": stab.stable_d, "v": stab.stable_v}
    if not require or set(require) - set(flags):
        raise ParameterError(f"select_poles require: expected letters of 'fdv', found {require!r}")
    keep = np.ones(len(stab.pole), bool)
    for c in require:
        keep &= flags[c]
    keep &= stab.frequency_hz > max(f_min_hz, 0.0)
    keep &= (stab.frequency_hz >= stab.f_lo_hz) & (stab.frequency_hz <= stab.f_hi_hz)
    n_any = int(np.count_nonzero(keep))
    # poles damped beyond twice the damping range can only form columns the damping criterion rejects
    keep &= np.abs(stab.damping_ratio) <= 2 * damping_range[1]
    idx = np.flatnonzero(keep)
    if idx.size == 0 and n_any:
        raise SolverError(
            f"select_poles: the {n_any} stable poles in {stab.f_lo_hz:g}..{stab.f_hi_hz:g} Hz are all damped "
            f"more than {2 * damping_range[1]:.0%}; check the data"
        )
    if idx.size == 0:
        raise SolverError(
            f"select_poles: no stable pole in {stab.f_lo_hz:g}..{stab.f_hi_hz:g} Hz over "
            f"{n_orders} model orders (tolerances f {stab.freq_tol:.1%}, zeta {stab.damp_tol:.0%}, "
            f"vector {stab.vec_tol:.0%}); raise the maximum order, narrow the band or check the data"
        )
    thin = 1
    if idx.size > max_poles:
        # thin uniformly over all solved orders (every thin-th, the top order kept), not the highest
        # orders only: the criteria below then count over the orders clustered, so short, share and
        # onset mean what they mean without the cap (the stability flags stay those against the
        # previous solved order)
        per_order = np.bincount(np.searchsorted(orders_all, stab.order[idx]), minlength=n_orders)
        thin = max(2, int(np.ceil(idx.size / max_poles)))
        while per_order[::-1][::thin].sum() > max_poles:
            thin += 1
        orders_all = orders_all[::-1][::thin][::-1]
        idx = idx[np.isin(stab.order[idx], orders_all)]
        n_orders = len(orders_all)
        min_orders = (max(4, int(np.ceil(min_length * n_orders))) if min_orders_given is None
                      else max(3, int(np.ceil(min_orders_given / thin))))
    solved = f"{n_orders} solved orders" if thin == 1 else \
        f"{n_orders} orders clustered (every {thin}th of the {n_solved} solved: more than {max_poles} stable poles)"
    f = stab.frequency_hz[idx]
    z = stab.damping_ratio[idx]
    l = stab.participation[idx]
    o = stab.order[idx]
    sfull = stab.stable[idx]
    clusters = []
    for seg in _segments(f, z, freq_tol, bw_fraction, damp_tol):
        if seg.size == 1:
            clusters.append(seg)
            continue
        clusters += [np.sort(seg[g]) for g in _cluster_segment(f[seg], z[seg], l[seg], freq_tol, damp_tol, vec_tol,
                                                                 bw_fraction)]
    clusters.sort(key=lambda g: int(g[0]))
    groups = _merge_split_clusters(clusters, f, z, l, o, freq_tol, vec_tol, bw_fraction)
    # per group: number of distinct orders and the lowest (the onset), medians of f and zeta
    lab, allmem, start, size = _group_layout(groups)
    og = o[allmem]
    srt = np.lexsort((og, lab))
    os_, ls_ = og[srt], lab[srt]
    new_order = np.ones(len(os_), bool)
    new_order[1:] = (os_[1:] != os_[:-1]) | (ls_[1:] != ls_[:-1])
    n_distinct = np.bincount(ls_[new_order], minlength=len(groups))
    onsets = os_[start]
    f_med = _group_medians(lab, f[allmem], start, size)
    z_med = _group_medians(lab, z[allmem], start, size)
    cols, rejected, n_noise = [], [], 0
    for gi, mem in enumerate(groups):
        n_sup = int(n_distinct[gi])
        if n_sup < max(3, min_orders // 2):
            n_noise += len(mem)
            continue
        fm, zm = float(f_med[gi]), float(z_med[gi])
        onset = int(onsets[gi])
        n_possible = len(orders_all) - int(np.searchsorted(orders_all, onset))  # orders >= onset
        share = n_sup / max(n_possible, 1)

        def rej(reason, detail, fm=fm, zm=zm, n_sup=n_sup, onset=onset, share=share):
            rejected.append(RejectedColumn(fm, zm, n_sup, onset, float(share), reason, detail))

        if not damping_range[0] <= zm <= damping_range[1]:
            rej("damping", f"median damping {zm:.3%} outside {damping_range[0]:.2%}..{damping_range[1]:.0%}")
            continue
        if n_sup < min_orders:
            rej("short", f"stable at {n_sup} orders, fewer than {min_orders} ({min_length:.0%} of the "
                         f"{solved})")
            continue
        if share < min_fraction:
            rej("intermittent", f"stable at {n_sup} of the {n_possible} orders from its onset {onset} "
                                f"({share:.0%} < {min_fraction:.0%})")
            continue
        s_frac = np.count_nonzero(sfull[mem]) / len(mem)
        if s_frac < min_stable:
            rej("unstable", f"only {s_frac:.0%} of its poles are stable in frequency, damping and vector "
                            f"(needs {min_stable:.0%})")
            continue
        score = np.abs(f[mem] - fm) / fm / max(freq_tol, bw_fraction * abs(zm)) + np.abs(z[mem] - zm) / max(abs(zm), 1e-12)
        rep = mem[np.argmin(score)]
        conf = float(min(1.0, share) * (0.5 + 0.5 * s_frac))
        if conf < min_confidence:
            rej("low_confidence", f"confidence {conf:.2f} < {min_confidence:g} (stable at {share:.0%} of the orders "
                                  f"from its onset, {s_frac:.0%} of its poles fully stable)")
            continue
        cols.append(dict(rep=rep, support=n_sup, spread=float(np.std(f[mem])), onset=onset, share=float(share),
                         conf=conf, fm=fm, zm=zm))
    if not cols:
        why: dict = {}
        for r in rejected:
            why[r.reason] = why.get(r.reason, 0) + 1
        words = ", ".join(f"{n} {k}" for k, n in sorted(why.items(), key=lambda kv: -kv[1])) or "none long enough"
        raise SolverError(
            f"select_poles: {idx.size} stable poles in {stab.f_lo_hz:g}..{stab.f_hi_hz:g} Hz but no "
            f"cluster (column of stable poles) passes (rejected: {words}); a mode needs a column stable at "
            f"{min_orders} or more of the {solved} ({min_length:.0%}) and at {min_fraction:.0%} of the orders "
            f"from its onset: a lower maximum order (max_order) asks for shorter columns, a narrower band "
            f"gives fewer noise poles, or pick the modes by frequency (modes=)"
        )
    cols.sort(key=lambda c: f[c["rep"]])
    # two kept columns that are one mode by frequency and participation (damping not compared):
    # keep the better supported
    keep_m = np.ones(len(cols), bool)
    if len(cols) > 1:
        reps = np.array([c["rep"] for c in cols])
        dd = _distance(f[reps], z[reps], l[reps], freq_tol, None, vec_tol, bw_fraction)
        i, j = np.triu_indices(len(cols), k=1)
        for a, b in zip(i[dd < 1], j[dd < 1]):
            if keep_m[a] and keep_m[b]:
                win, lose = (a, b) if cols[a]["support"] >= cols[b]["support"] else (b, a)
                keep_m[lose] = False
                c = cols[lose]
                rejected.append(RejectedColumn(c["fm"], c["zm"], c["support"], c["onset"], c["share"], "duplicate",
                                               f"same mode as the better supported column at {f[cols[win]['rep']]:.2f} Hz"))
    cols = [c for c, k in zip(cols, keep_m) if k]
    # a short column inside the half-power band of a much longer one: a shadow of its peak
    keep_m = np.ones(len(cols), bool)
    for a in range(len(cols)):
        for b in range(len(cols)):
            ca, cb = cols[a], cols[b]
            if a == b or not keep_m[a] or cb["support"] >= shadow_support * ca["support"]:
                continue
            if abs(cb["fm"] - ca["fm"]) < shadow_bw * 2 * abs(ca["zm"]) * ca["fm"]:
                keep_m[b] = False
                rejected.append(RejectedColumn(cb["fm"], cb["zm"], cb["support"], cb["onset"], cb["share"], "shadow",
                                               f"{cb['support']} orders, within {shadow_bw:g} half-power bandwidth of "
                                               f"the mode at {ca['fm']:.2f} Hz ({ca['support']} orders)"))
    cols = [c for c, k in zip(cols, keep_m) if k]
    reps = np.array([c["rep"] for c in cols])
    rejected.sort(key=lambda r: r.frequency_hz)
    return SelectedPoles(
        pole=stab.pole[idx][reps],
        participation=l[reps].T,
        support=np.array([c["support"] for c in cols]),
        order=o[reps],
        spread_hz=np.array([c["spread"] for c in cols]),
        onset=np.array([c["onset"] for c in cols]),
        share=np.array([c["share"] for c in cols]),
        confidence=np.array([c["conf"] for c in cols]),
        rejected=tuple(rejected),
        n_noise_poles=n_noise,
        min_orders=int(min_orders),
    )


def select_poles_at(
    stab: StabilizationResult,
    frequencies_hz,
    *,
    tol: float = 0.02,
) -> SelectedPoles:
    """Manual selection: for each requested frequency the best pole within ``tol`` (fraction).

    "Best" is the highest order among the stable poles near the frequency; where
    none is stable the most stable status wins ("s" > "d"/"v" > "f" > "o"),
    with a warning.  A frequency with no pole within ``tol`` raises
    :class:`ParameterError` naming it.
    """
    req = np.asarray(list(np.atleast_1d(frequencies_hz)), dtype=float)
    if req.size == 0 or not np.all(np.isfinite(req)) or np.any(req <= 0):
        raise ParameterError(f"--modes: expected positive frequencies in Hz, found {req.tolist()}")
    rank = {"s": 4, "d": 3, "v": 3, "f": 2, "o": 1}
    rk = np.array([rank[s] for s in stab.status]) if len(stab.status) else np.zeros(0, int)
    chosen = []
    for fq in req:
        near = np.flatnonzero(np.abs(stab.frequency_hz - fq) <= tol * fq)
        if near.size == 0:
            raise ParameterError(
                f"--modes: no pole within {tol:.0%} of {fq:g} Hz in {stab.f_lo_hz:g}..{stab.f_hi_hz:g} Hz"
            )
        best = near[np.lexsort((-np.abs(stab.frequency_hz[near] - fq), stab.order[near], rk[near]))[-1]]
        if stab.status[best] != "s":
            warnings.warn(
                f"--modes {fq:g} Hz: no stable pole nearby; using a pole with status "
                f"{str(stab.status[best])!r} at {stab.frequency_hz[best]:.2f} Hz (order {stab.order[best]})",
                EmacorrWarning,
                stacklevel=2,
            )
        chosen.append(best)
    ch = np.asarray(chosen)
    if len(np.unique(ch)) < len(ch):
        raise ParameterError(f"--modes: two requested frequencies map to the same pole ({req.tolist()} Hz)")
    srt = np.argsort(stab.frequency_hz[ch], kind="stable")
    ch = ch[srt]
    return SelectedPoles(
        pole=stab.pole[ch],
        participation=stab.participation[ch].T,
        support=np.ones(len(ch), int),
        order=stab.order[ch],
        spread_hz=np.zeros(len(ch)),
    )
