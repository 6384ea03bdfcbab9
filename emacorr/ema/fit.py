"""One call from FRFs to modes: order plan -> pLSCF -> stabilization -> selection -> refinement -> LSFD -> quality.

Band edges: the fit uses a band wider than the one reported (on each side ``g`` to ``2 g``,
``g = guard * (width + f_hi / 2) + 5 lines``, ``guard`` 0.2, the edge at a valley of the first CMIF curve so
that it does not cut a resonance; inside the data): a mode just outside the reported band is
fitted as a mode rather than absorbed into the residuals or into a biased neighbour, and a
mode just inside keeps its poles in the middle of the fitted data.  Every mode in the wider
band enters the LSFD model (with the upper and lower residuals); only those inside the
reported band are returned.  Columns whose mode lies in the guard zone are listed among the
rejected columns with reason "out_of_band".  After LSFD, modes whose shape is nearly fully
complex (MPC below ``min_mpc``, default 0.6, with three or more responses: the random shape of a noise
pole) are rejected (reason "mpc") and the LSFD is repeated without them until every shape passes
(again after the refinement).  With three or more FRFs, columns of stable poles in the band at
least ``NEAR_MISS`` (1.2) times the length required but rejected as intermittent, low-confidence,
unstable or shadow, or rejected as short with at least 85 % of the length and 20 orders, are named in
a warning: on the virtual housing test they include the as-built
2704.89, 2829.84 and 2914.78 Hz modes.  A reported band the modes reproduce worse than
``POOR_RECONSTRUCTION`` (0.3) is warned about; refinement is skipped where the model fits the
fitted band worse than ``REFINE_MAX_MISFIT`` (0.15 weighted) and its poles are kept only when
the whole fitted band is then fitted better.

With fewer than three FRFs neither the vector criterion nor MPC can tell a computational pole from
a mode (one FRF: every participation vector and every shape is a scalar), and a high model order
fits the noise of the curve with stable columns.  There each mode must carry its own resonance
(reason "weak"): in its half-power band (``|f - f_r| <= zeta_r f_r``) its own term of the LSFD
synthesis must make up at least ``min_share`` (default 0.5) of the measured FRF (norm ratio), and
the mode must be needed: with the LSFD repeated without it, the reconstruction error within two
half-power bandwidths of it must be at least ``min_share`` (a mode whose removal the rest of the
model absorbs is spurious).  The weakest mode by either measure is dropped and the LSFD repeated
until every mode passes; the order-ceiling check sees the first measure only (a heavily damped
mode of a narrow band may need the raised order that a late, removable column asks for).  On the real plate (80-500 Hz, the columns of a 141-order fit) the five
published modes carry 0.88-1.08 of their band and leave an error of 0.70-1.01 when removed; the
extra columns 0.08-0.48 and 0.17-0.45.
This runs before the order-ceiling check, so a late computational column does not raise the order.

Refinement (``refine``, default on; not with ``modes_hz``): the selected poles, those of the guard
zone included, are refined on the FRF lines around each mode (:mod:`.refine`: output-error least
squares over the LSFD model in windows of 2.5 half-power bandwidths), so that a mode's estimate
rests on the lines around it rather than on the band and the model order pLSCF took it from.  On
the real plate (one FRF) the five modes then agree within 0.06 % across eight bands (0.1-0.3 %
for the 3 % damped ones without it; tests/ema/test_band_invariance.py); ``guard`` 0.2 (was 0.1)
keeps the neighbours of a narrow band's modes in the model.

Where the FRFs carry coherence, pLSCF and LSFD weight each line by the square root of the mean
coherence (``coherence_weights``): lines the excitation did not reach count less.
"""

from __future__ import annotations

import time
import warnings
from dataclasses import dataclass, field, replace

import numpy as np

from ..errors import EmacorrWarning, ParameterError
from ..frf import FRFSet
from ..modes import ModeSet
from .indicators import cmif
from .lsfd import LSFDResult, lsfd, synthesize
from .order import OrderPlan, plan_orders
from .plscf import PoleEstimates, plscf
from .quality import ReconstructionError, auto_mac, mcf, mpc, mpd, reconstruction_error
from .refine import RefinedPoles, refine_poles
from .selection import RejectedColumn, SelectedPoles, select_poles, select_poles_at
from .stabilization import StabilizationResult, stabilize
from .weighting import weight_outputs

__all__ = ["FitResult", "fit"]

#: a column that starts in the top (1 - LATE_ONSET) of the orders means the ceiling limits what is found
LATE_ONSET = 0.6
#: automatic ceiling: raised by this factor, at most MAX_RAISES times
RAISE_FACTOR = 1.6
MAX_RAISES = 2
#: only a mode at least this confident (see :mod:`.selection`) raises the ceiling
RAISE_CONFIDENCE = 0.6


@dataclass(frozen=True, eq=False)
class FitResult:
    """Everything a fit produced.

    ``modes`` complex shapes (unit modal A where a driving point exists),
    ``normal_modes`` their real approximation (unit modal mass where scaled),
    ``mpc``, ``mpd_deg``, ``mcf``, ``confidence`` per mode, ``auto_mac`` (n_m, n_m),
    ``reconstruction`` the relative FRF reconstruction error, ``synthesised``
    the fitted FRFs on ``band_frf``'s axis (the reported band), ``elapsed_s`` the wall time,
    ``order_plan`` the model orders used and why, ``fit_band_hz`` the (wider) band fitted,
    ``warnings`` what the user should know (also issued as :class:`EmacorrWarning`).
    ``lsfd`` holds the whole model fitted (modes of the guard zone included).
    """

    modes: ModeSet
    normal_modes: ModeSet
    poles: PoleEstimates
    stabilization: StabilizationResult
    selected: SelectedPoles
    lsfd: LSFDResult
    mpc: np.ndarray
    mpd_deg: np.ndarray
    mcf: np.ndarray
    auto_mac: np.ndarray
    reconstruction: ReconstructionError
    band_frf: FRFSet
    synthesised: np.ndarray
    cmif: np.ndarray
    elapsed_s: float
    order_plan: OrderPlan | None = None
    fit_band_hz: tuple[float, float] | None = None
    warnings: tuple = field(default=())
    refinement: RefinedPoles | None = None
    refined_index: np.ndarray | None = None  # per reported mode: its index in ``refinement``

    @property
    def confidence(self) -> np.ndarray:
        c = self.selected.confidence
        return np.full(len(self.modes), np.nan) if c is None else np.asarray(c)

    @property
    def rejected(self) -> tuple[RejectedColumn, ...]:
        return tuple(self.selected.rejected)

    def summary(self) -> dict:
        """The JSON-ready summary printed by ``emacorr fit --json``."""
        sel = self.selected
        conf = self.confidence
        modes = []
        for k, (f, z, a, c) in enumerate(zip(self.modes.frequency_hz, self.modes.damping_ratio, self.mpc, self.mcf)):
            m = {"frequency_hz": float(f), "damping_ratio": float(z), "mpc": float(a), "mcf": float(c),
                 "mpd_deg": float(self.mpd_deg[k])}
            rf = self.refinement
            if rf is not None and self.refined_index is not None and rf.accepted:
                j = int(self.refined_index[k])
                m.update(refined=bool(rf.refined[j]), frequency_shift=float(rf.frequency_shift[j]))
            else:
                m.update(refined=False, frequency_shift=0.0)
            if sel.confidence is not None:
                m.update(confidence=float(conf[k]), n_orders=int(sel.support[k]), onset_order=int(sel.onset[k]),
                         share=float(sel.share[k]))
            modes.append(m)
        out = {
            "modes": modes,
            "reconstruction_error": float(self.reconstruction.overall),
            "elapsed_s": float(self.elapsed_s),
        }
        if self.order_plan is not None:
            out["order_range"] = self.order_plan.as_dict()
        if self.fit_band_hz is not None:
            out["band_hz"] = [float(self.band_frf.frequency_hz[0]), float(self.band_frf.frequency_hz[-1])]
            out["fit_band_hz"] = [float(x) for x in self.fit_band_hz]
        rf = self.refinement
        if rf is None:
            out["refinement"] = {"enabled": False}
        else:
            out["refinement"] = {"enabled": True, "accepted": bool(rf.accepted),
                                 "n_refined": int(np.sum(rf.refined)) if rf.accepted else 0, "n_poles": int(len(rf.poles)),
                                 "misfit_before": float(rf.misfit_before), "misfit_after": float(rf.misfit_after),
                                 "n_evaluations": int(rf.n_evaluations), "note": rf.note}
        out["rejected_columns"] = [r.as_dict() for r in self.rejected]
        out["warnings"] = list(self.warnings)
        return out


def _fit_band(frf: FRFSet, lo: float, hi: float, guard: float) -> tuple[float, float]:
    """The band fitted: ``[lo, hi]`` widened on each side by ``g`` to ``2 g``
    (``g = guard * (hi - lo) + guard * hi / 2 + 5 lines``: a narrow band far from 0 Hz gets a guard
    of a few half-power bandwidths of its heavily damped neighbours too), the edge placed at the lowest point of the first CMIF
    curve in that range (a valley between modes, not on a resonance), clipped to the data."""
    f = frf.frequency_hz
    if guard <= 0 or len(f) < 2:
        return lo, hi
    df = float(np.median(np.diff(f)))
    g = guard * (hi - lo) + 0.5 * guard * hi + 5 * df
    c = cmif(frf)[0]

    def valley(a, b, default):
        m = np.flatnonzero((f >= a) & (f <= b))
        return float(f[m[np.argmin(c[m])]]) if m.size else default

    new_lo = valley(lo - 2 * g, lo - g, lo - g) if lo - g > f[0] else float(f[0])
    new_hi = valley(hi + g, hi + 2 * g, hi + g) if hi + g < f[-1] else float(f[-1])
    return max(float(f[0]), min(lo, new_lo)), min(float(f[-1]), max(hi, new_hi))


def _ceiling_limited(sel: SelectedPoles, top: int, lo: float, hi: float) -> bool:
    """A confident mode whose column only starts in the top orders: the ceiling limits what is found."""
    if sel.onset is None or not len(sel):
        return False
    f = sel.frequency_hz
    return bool(np.any((sel.onset > LATE_ONSET * top) & (sel.confidence >= RAISE_CONFIDENCE) & (f >= lo) & (f <= hi)))


def _own_share(frf: FRFSet, res: LSFDResult, flo: float, fhi: float) -> np.ndarray:
    """Per mode of ``res``: norm of its own synthesis term over the norm of the measured FRFs in its
    half-power band (at least the nearest line)."""
    fb = frf.band(flo, fhi)
    f = fb.frequency_hz
    h = np.asarray(fb.data)
    poles = np.asarray(res.modes.poles)
    fr, zr = np.abs(poles) / (2 * np.pi), -poles.real / np.abs(poles)
    df = float(np.median(np.diff(f))) if len(f) > 1 else 0.0
    out = np.zeros(len(poles))
    for m in range(len(poles)):
        k = np.abs(f - fr[m]) <= max(abs(zr[m]) * fr[m], 0.5 * df)
        if not np.any(k):
            k = np.abs(f - fr[m]) == np.min(np.abs(f - fr[m]))
        rm = res.residues[..., m:m + 1]
        zero = np.zeros(rm.shape[:2])
        hm = synthesize(f[k], poles[m:m + 1], rm, zero, zero, res.kind)
        den = float(np.linalg.norm(h[..., k]))
        out[m] = float(np.linalg.norm(hm)) / den if den > 0 else 0.0
    return out


def _needed(frf: FRFSet, sel: SelectedPoles, flo: float, fhi: float, *, residuals, coherence_weights) -> np.ndarray:
    """Per mode of ``sel``: the reconstruction error of the measured FRFs within two half-power
    bandwidths of it (``|f - f_r| <= 2 zeta_r f_r``) when the LSFD is repeated without it."""
    fb = frf.band(flo, fhi)
    f, h = fb.frequency_hz, np.asarray(fb.data)
    fr, zr = sel.frequency_hz, np.abs(sel.damping_ratio)
    out = np.ones(len(sel))
    for m in range(len(sel)):
        k = np.abs(f - fr[m]) <= 2 * zr[m] * fr[m]
        if not np.any(k):
            continue
        res = lsfd(frf, np.delete(sel.pole, m), f_lo_hz=flo, f_hi_hz=fhi, residuals=residuals,
                   coherence_weights=coherence_weights)
        den = float(np.linalg.norm(h[..., k]))
        out[m] = float(np.linalg.norm((h - res.synthesize(f))[..., k])) / den if den > 0 else 0.0
    return out


def _drop_weak(frf, sel, flo, fhi, *, residuals, coherence_weights, min_share, use_need=True):
    """Few FRFs: drop, one at a time, the weakest mode that carries less than ``min_share`` of the FRF in
    its half-power band or without which the rest of the model still reproduces the FRF around it
    to better than ``min_share`` (see the module doc)."""
    extra = []
    what = "single FRF" if frf.shape[0] * frf.shape[1] == 1 else "few FRFs"
    while len(sel) > 1:
        res = lsfd(frf, sel.pole, f_lo_hz=flo, f_hi_hz=fhi, residuals=residuals, coherence_weights=coherence_weights)
        share = _own_share(frf, res, flo, fhi)
        need = (_needed(frf, sel, flo, fhi, residuals=residuals, coherence_weights=coherence_weights) if use_need
                else np.ones(len(sel)))
        score = np.minimum(share, need)
        b = int(np.argmin(score))
        if score[b] >= min_share:
            break
        if share[b] < min_share:
            why = f"its own LSFD term is {share[b]:.2f} of the measured FRF in its half-power band"
        else:
            why = f"without it the LSFD reproduces the FRF within two half-power bandwidths to {need[b]:.2f}"
        extra.append(RejectedColumn(float(sel.frequency_hz[b]), float(sel.damping_ratio[b]), int(sel.support[b]),
                                    int(sel.onset[b]), float(sel.share[b]), "weak",
                                    f"{why} (< {min_share:g}: a curve-fit pole, not a resonance of the {what})"))
        sel = sel.take(np.setdiff1d(np.arange(len(sel)), [b]))
    return sel, extra


def _drop_mpc(frf, sel, res, min_mpc, lsq):
    """Reject modes whose LSFD shape MPC is below ``min_mpc`` (reason "mpc") and repeat the LSFD until
    every remaining shape passes (removing one mode changes the others' shapes)."""
    out = []
    for _ in range(len(sel)):
        a = mpc(res.modes.shapes)
        bad = np.flatnonzero(a < min_mpc)
        if not bad.size or bad.size >= len(sel):
            break
        for b in bad:
            out.append(RejectedColumn(float(sel.frequency_hz[b]), float(sel.damping_ratio[b]), int(sel.support[b]),
                                      int(sel.onset[b]), float(sel.share[b]), "mpc",
                                      f"LSFD shape MPC {a[b]:.2f} < {min_mpc:g} (a noise pole's random shape)"))
        sel = sel.take(np.setdiff1d(np.arange(len(sel)), bad))
        res = lsfd(frf, sel.pole, **lsq)
    return sel, res, out


def _misfit(frf, res, lsq) -> float:
    """||W (H - H_model)||^2 / ||W H||^2 over the fitted band (W the LSFD's coherence weights)."""
    fb = frf.band(max(lsq["f_lo_hz"], np.nextafter(0.0, 1.0)), lsq["f_hi_hz"])
    h = np.asarray(fb.data)
    d = h - res.synthesize(fb.frequency_hz)
    w2 = np.ones(h.shape[-1])
    if lsq["coherence_weights"] and fb.coherence is not None:
        w2 = np.clip(np.mean(fb.coherence, axis=(0, 1)), 0.0, 1.0)
    num = float(np.sum((np.abs(d) ** 2).sum(axis=(0, 1)) * w2))
    den = float(np.sum((np.abs(h) ** 2).sum(axis=(0, 1)) * w2))
    return num / den if den > 0 else 0.0


def _no_mode_note(rejected, lo: float, hi: float, n_max: int = 4) -> str:
    """'no mode in lo..hi Hz', naming the rejected columns of the band (longest first) and why."""
    near = sorted((r for r in rejected if lo <= r.frequency_hz <= hi and r.reason != "out_of_band"),
                  key=lambda r: -r.n_orders)
    if not near:
        return f"no mode in {lo:g}..{hi:g} Hz (no column of stable poles there)"
    words = "; ".join(f"{r.frequency_hz:.1f} Hz {r.reason} ({r.detail})" for r in near[:n_max])
    more = f"; {len(near) - n_max} more in fit --json rejected_columns" if len(near) > n_max else ""
    return (f"no mode in {lo:g}..{hi:g} Hz; stable columns rejected there: {words}{more}. "
            f"Widen the band (away from the data edge) or set --max-order / --modes")


#: refine="auto" refines the poles of sets of at most this many FRFs.  With many FRFs pLSCF's poles
#: rest on all of them and the refinement moves them by less than the noise (virtual housing test,
#: 348 FRFs: weighted misfit 0.4-2.5 % lower, the 13 well-separated modes unchanged within 0.01 %;
#: bench_ema's 348 FRFs: 4e-6 -> 2e-6 frequency error) at about a third of the fit's time; with one
#: or a few FRFs the equation-error bias is what moves the poles with the band (the real plate:
#: 0.3 % -> 0.06 % across eight bands), and with tens the refined shapes expose split and
#: computational poles to the MPC test (a 5 % damped 9-FRF synthetic: 7 modes -> the true 5)
AUTO_REFINE_MAX_FRFS = 64
#: fewest lines a band must hold to be fitted (the lowest orders need a few lines per unknown)
MIN_LINES = 8
#: refinement only where the modal model fits the fitted band to at least this weighted misfit
#: (||W(H - H_model)||^2 / ||W H||^2; the plate's bands 0.02-0.08, a band whose neighbour mode the
#: model lacks 0.42)
REFINE_MAX_MISFIT = 0.15
#: a reported band reproduced worse than this (reconstruction error) gets a warning
POOR_RECONSTRUCTION = 0.3

#: a rejected column at least this many times the "short" threshold long is a near miss (warned about;
#: shorter ones are the noise columns of almost every fit)
NEAR_MISS = 1.2
_NEAR_MISS_REASONS = ("short", "intermittent", "low_confidence", "shadow", "unstable")
#: a column rejected as short is a near miss from NEAR_MISS_SHORT of the length required, and only if
#: it is stable at NEAR_MISS_MIN_ORDERS orders or more (the few-order noise columns of a clean fit are not)
NEAR_MISS_SHORT = 0.85
NEAR_MISS_MIN_ORDERS = 20


def _near_miss_note(rejected, lo: float, hi: float, long: float, n_max: int = 5) -> str | None:
    """A warning naming the long columns of stable poles in ``lo..hi`` that did not become modes for
    a reason a close or late-separating mode can fail (see ``_NEAR_MISS_REASONS``); None if none."""
    near = sorted((r for r in rejected if lo <= r.frequency_hz <= hi and r.reason in _NEAR_MISS_REASONS
                   and (r.n_orders >= max(NEAR_MISS_SHORT * long, NEAR_MISS_MIN_ORDERS) if r.reason == "short"
                        else r.n_orders >= NEAR_MISS * long)),
                  key=lambda r: -r.n_orders)
    if not near:
        return None
    words = ", ".join(f"{r.frequency_hz:.1f} Hz {r.reason} ({r.n_orders} orders from {r.onset_order})"
                      for r in near[:n_max])
    more = f" and {len(near) - n_max} more" if len(near) > n_max else ""
    return (f"{len(near)} long column(s) of stable poles in {lo:g}..{hi:g} Hz not kept as modes: {words}{more}; "
            f"they may be modes the criteria missed (close modes, a late onset): check the stabilization chart "
            f"(fit --plot), fit a narrower band or name them with --modes")


def fit(
    frf: FRFSet,
    *,
    band_hz: tuple[float, float] | None = None,
    max_order: int | None = None,
    min_order: int = 2,
    order_step: int = 1,
    modes_hz=None,
    freq_tol: float = 0.01,
    damp_tol: float = 0.05,
    vec_tol: float = 0.02,
    select_kw: dict | None = None,
    residuals: bool = True,
    guard: float = 0.2,
    min_mpc: float = 0.6,
    min_share: float = 0.5,
    coherence_weights: bool = True,
    refine: bool | str = "auto",
    output_weights: bool = False,
) -> FitResult:
    """Identify the modes of ``frf`` in ``band_hz``.

    ``max_order`` None (the default) plans the orders from the data (:mod:`.order`: band,
    lines, references and a CMIF mode count) and raises the ceiling when columns of stable
    poles still start near the top; an integer is used as given (with a warning when the
    ceiling limits what is found).  Orders ``min_order..max_order`` (step ``order_step``) are
    solved by pLSCF on the band widened by ``guard`` (see the module doc); poles are marked
    stable (``freq_tol``, ``damp_tol``, ``vec_tol`` against the previous order), then selected
    automatically by clustering (:func:`.select_poles`, options ``select_kw``), or manually
    near the frequencies ``modes_hz``; automatically selected poles are refined on the lines
    around each mode (``refine``: ``"auto"`` for sets of at most ``AUTO_REFINE_MAX_FRFS`` FRFs,
    ``True`` always, ``False`` never; :mod:`.refine`); LSFD gives shapes and residuals.
    ``output_weights`` (default off, ``--weight-outputs``): the order plan and the poles are estimated
    (and selected, refined, MPC-tested) on the FRFs with each output divided by its RMS over the fitted
    band (:mod:`.weighting`), so that they do not depend on each output's units or scale; the reported
    residues are fitted to the data as given.  Off by default: on the virtual housing test (output RMS
    spread 600x, noise 1 % of each output's RMS) it changes which of the close 2704-2915 Hz columns
    become modes.
    """
    t0 = time.perf_counter()
    if refine not in (True, False, "auto"):
        raise ParameterError(f"fit refine: expected True, False or 'auto', found {refine!r}")
    if refine == "auto":
        refine = frf.shape[0] * frf.shape[1] <= AUTO_REFINE_MAX_FRFS
    if band_hz is None:
        band_hz = (float(frf.frequency_hz[0]), float(frf.frequency_hz[-1]))
    lo, hi = (float(x) for x in band_hz)
    if not min_order >= 1:
        raise ParameterError(f"fit orders: min_order: expected >= 1, found {min_order}")
    if not order_step >= 1:
        raise ParameterError(f"fit orders: order_step: expected >= 1, found {order_step}")
    if max_order is not None and not max_order >= min_order:
        raise ParameterError(f"fit orders: max_order: expected at least min_order ({min_order}), found {max_order}")
    if not hi > lo:
        raise ParameterError(f"fit band: expected f_hi_hz > f_lo_hz, found {lo:g}..{hi:g} Hz")
    f_all = frf.frequency_hz
    if lo > f_all[-1] or hi < f_all[0]:
        raise ParameterError(f"fit band {lo:g}..{hi:g} Hz lies outside the data of {frf.name or 'the FRF set'} "
                             f"({f_all[0]:g}..{f_all[-1]:g} Hz)")
    lo, hi = max(lo, float(f_all[0])), min(hi, float(f_all[-1]))  # the band the data hold (messages quote it)
    n_in = int(np.count_nonzero((f_all >= lo) & (f_all <= hi)))
    if n_in < MIN_LINES:
        raise ParameterError(f"fit band {band_hz[0]:g}..{band_hz[1]:g} Hz: {frf.name or 'the FRF set'} holds {n_in} "
                             f"line(s) there ({f_all[0]:g}..{f_all[-1]:g} Hz in all, {len(f_all)} lines); a fit "
                             f"needs at least {MIN_LINES}")
    flo, fhi = _fit_band(frf, lo, hi, float(guard)) if modes_hz is None else (lo, hi)
    orig = frf
    if output_weights and frf.shape[0] > 1:  # the poles from outputs of equal weight (.weighting)
        frf = weight_outputs(frf, flo, fhi)
    if max_order is None:
        plan = plan_orders(frf.band(flo, fhi), min_order=int(min_order), step=int(order_step))
    else:
        plan = OrderPlan(int(min_order), int(max_order), int(order_step), None, "user",
                         f"orders {min_order}..{max_order} as given")
    notes = []
    weights = None
    if coherence_weights and frf.coherence is not None:
        weights = np.sqrt(np.clip(np.mean(frf.band(flo, fhi).coherence, axis=(0, 1)), 0.0, 1.0))
    weak: list = []
    while True:
        pe = plscf(frf, f_lo_hz=flo, f_hi_hz=fhi, orders=plan.orders, weights=weights)
        st = stabilize(pe, freq_tol=freq_tol, damp_tol=damp_tol, vec_tol=vec_tol)
        if modes_hz is not None:
            sel = select_poles_at(st, modes_hz)
            break
        sel = select_poles(st, **(select_kw or {}))
        weak = []
        if frf.shape[0] * frf.shape[1] < 3 and min_share > 0:
            sel, weak = _drop_weak(frf, sel, flo, fhi, residuals=residuals, coherence_weights=coherence_weights,
                                   min_share=min_share, use_need=False)
        if not _ceiling_limited(sel, plan.max_order, lo, hi):
            break
        if frf.shape[0] >= 3 and min_mpc > 0 and len(sel) > 1:
            # only a column the selection keeps as a mode raises the order: the MPC test (below, after
            # the order is settled) rejects the late columns of noise poles (random shapes)
            lsq0 = {"f_lo_hz": flo, "f_hi_hz": fhi, "residuals": residuals, "coherence_weights": coherence_weights}
            phys, _res0, _bad = _drop_mpc(frf, sel, lsfd(frf, sel.pole, **lsq0), min_mpc, lsq0)
            if not _ceiling_limited(phys, plan.max_order, lo, hi):
                break
        if plan.source == "auto" and plan.raised < MAX_RAISES and plan.max_order < plan.cap:
            top = int(min(plan.cap, np.ceil(RAISE_FACTOR * plan.max_order)))
            plan = OrderPlan(plan.min_order, top, plan.step, plan.n_modes_estimate, "auto",
                             f"{plan.reason}; raised to {top} (stable columns started near the top order)",
                             raised=plan.raised + 1, cap=plan.cap)
            continue
        opt = "the order ceiling you gave" if plan.source == "user" else "the automatic order ceiling"
        n_lines = int(np.count_nonzero((f_all >= flo) & (f_all <= fhi)))
        more = int(np.ceil(RAISE_FACTOR * plan.max_order))
        # pLSCF needs more lines than the order: past that only a narrower band (fewer modes) helps
        advice = (f"try --max-order {more} or a narrower band" if more < n_lines else
                  f"the {n_lines} lines of the fitted band allow no higher order: fit a narrower band")
        notes.append(f"stable columns still start near the top model order {plan.max_order} in {lo:g}..{hi:g} Hz: "
                     f"{opt} may limit the modes found; {advice}")
        break
    if modes_hz is None and frf.shape[0] * frf.shape[1] < 3 and min_share > 0:
        # the order is settled: now also drop the modes the rest of the model does not need
        sel, more = _drop_weak(frf, sel, flo, fhi, residuals=residuals, coherence_weights=coherence_weights,
                               min_share=min_share)
        weak = list(weak) + more
    kw = select_kw or {}
    long = sel.min_orders or kw.get("min_orders") or max(4, int(np.ceil(kw.get("min_length", 0.2) * len(plan.orders))))
    lsq = {"f_lo_hz": flo, "f_hi_hz": fhi, "residuals": residuals, "coherence_weights": coherence_weights}
    res = lsfd(frf, sel.pole, **lsq)
    extra = list(weak)
    check_mpc = modes_hz is None and res.modes.shapes.shape[0] >= 3
    if check_mpc:
        sel, res, bad = _drop_mpc(frf, sel, res, min_mpc, lsq)
        extra += bad
    refined = None
    m_start = _misfit(frf, res, lsq) if refine and len(sel) and modes_hz is None else None
    if m_start is not None and m_start > REFINE_MAX_MISFIT:
        notes.append(f"pole refinement skipped: the modal model fits {flo:g}..{fhi:g} Hz only to a weighted misfit "
                     f"of {m_start:.2f} (> {REFINE_MAX_MISFIT:g}): modes are missing from it or the data are not "
                     f"modal there, and refined poles would bend towards what is missing")
        refined = RefinedPoles(sel.pole.copy(), sel.pole.copy(), np.zeros(len(sel), bool), np.nan, np.nan, 0,
                               "skipped: the model does not describe the fitted band", accepted=False,
                               misfit_before=m_start, misfit_after=m_start)
    elif m_start is not None:
        # the poles that fit the FRFs best around each mode (output error, .refine): what the
        # linearised pLSCF poles of one order leave to the band and the order; kept only when the
        # whole model then fits the fitted band better (a window can gain by bending a pole
        # towards a mode the model lacks)
        refined = refine_poles(frf, sel.pole, f_lo_hz=flo, f_hi_hz=fhi, start=res, residuals=residuals,
                               coherence_weights=coherence_weights)
        if not np.any(refined.refined):
            refined = replace(refined, accepted=False, misfit_before=m_start, misfit_after=m_start)
        else:
            res2 = lsfd(frf, refined.poles, **lsq)
            m0, m1 = m_start, _misfit(frf, res2, lsq)
            if m1 < m0:
                sel, res = replace(sel, pole=refined.poles), res2
                if check_mpc:
                    sel, res, bad = _drop_mpc(frf, sel, res, min_mpc, lsq)
                    extra += bad
            why = "" if m1 < m0 else (f"the estimated poles were kept: the refined ones fit {flo:g}..{fhi:g} Hz "
                                      f"no better (weighted misfit {m1:.4g} against {m0:.4g})")
            refined = replace(refined, accepted=bool(m1 < m0), misfit_before=m0, misfit_after=min(m0, m1),
                              note="; ".join(x for x in (why, refined.note) if x))
    if frf is not orig:  # the residues (shapes) of the data as measured
        frf = orig
        res = lsfd(frf, sel.pole, **lsq)
    fsel = sel.frequency_hz
    inside = np.flatnonzero((fsel >= lo) & (fsel <= hi))
    for b in np.setdiff1d(np.arange(len(sel)), inside):
        extra.append(RejectedColumn(float(fsel[b]), float(sel.damping_ratio[b]), int(sel.support[b]),
                                    int(sel.onset[b]) if sel.onset is not None else int(sel.order[b]),
                                    float(sel.share[b]) if sel.share is not None else 1.0, "out_of_band",
                                    f"fitted in the guard zone {flo:g}..{fhi:g} Hz, outside the reported band "
                                    f"{lo:g}..{hi:g} Hz (kept in the LSFD model)"))
    rep = sel.take(inside, extra_rejected=extra)
    if len(inside) == 0:
        notes.append(_no_mode_note(rep.rejected, lo, hi))
    elif modes_hz is None and frf.shape[0] * frf.shape[1] >= 3:
        # (with one or two FRFs the long rejected columns are curve-fit poles: on the real plate none
        # of them lies at a published mode; there the 'weak' test decides)
        nm = _near_miss_note(rep.rejected, lo, hi, long)
        if nm:
            notes.append(nm)
    for n in notes:
        warnings.warn(n, EmacorrWarning, stacklevel=2)
    band = frf.band(max(lo, np.nextafter(0.0, 1.0)), hi)
    syn = res.synthesize(band.frequency_hz)
    rec = reconstruction_error(band, syn)
    if len(inside) and rec.overall > POOR_RECONSTRUCTION:
        n = f"the {len(inside)} modes reproduce the FRFs of {lo:g}..{hi:g} Hz only to a reconstruction error of " \
            f"{rec.overall:.2f}: they may not describe these data (noise, too few lines per mode, modes outside " \
            f"the model); check the FRF overlay (frf_overlay.png) before using them"
        notes.append(n)
        warnings.warn(n, EmacorrWarning, stacklevel=2)
    modes, normal = res.modes.select(inside), res.normal_modes.select(inside)
    df = float(np.median(np.diff(band.frequency_hz))) if band.n_lines > 1 else 0.0
    narrow = [(f, z) for f, z in zip(modes.frequency_hz, modes.damping_ratio) if 2 * z * f < df]
    if narrow:
        n = (f"{len(narrow)} mode(s) have a half-power bandwidth (2 zeta f) narrower than the line spacing "
             f"{df:g} Hz: " + ", ".join(f"{f:.2f} Hz ({100 * z:.3g} %)" for f, z in narrow[:6])
             + "; their damping is not resolved by these lines (longer records give finer lines)")
        notes.append(n)
        warnings.warn(n, EmacorrWarning, stacklevel=2)
    shapes = modes.shapes
    return FitResult(
        modes=modes,
        normal_modes=normal,
        poles=pe,
        stabilization=st,
        selected=rep,
        lsfd=res,
        mpc=mpc(shapes),
        mpd_deg=mpd(shapes),
        mcf=mcf(shapes),
        auto_mac=auto_mac(normal.shapes),
        reconstruction=rec,
        band_frf=band,
        synthesised=syn,
        cmif=cmif(band),
        elapsed_s=time.perf_counter() - t0,
        order_plan=plan,
        fit_band_hz=(flo, fhi),
        warnings=tuple(notes),
        refinement=refined,
        refined_index=(None if refined is None else  # each reported mode's entry in the refinement
                       np.array([int(np.argmin(np.abs((refined.poles if refined.accepted else refined.initial) - p)))
                                 for p in modes.poles], dtype=int)),
    )
