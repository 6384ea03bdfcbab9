"""EMA figures (matplotlib): stabilization chart, CMIF / MIF, FRF overlay, coherence.

Each function takes data and an optional ``ax``, draws, and returns the ax;
nothing calls ``show()``.  Without an ax a new :class:`matplotlib.figure.Figure`
is made (no pyplot, so no GUI backend is touched).  Save with
:func:`emacorr.report.correlation_plots.save_figure` (atomic).
"""

from __future__ import annotations

import numpy as np

from ..errors import DimensionError, ParameterError
from ._figure import new_ax

__all__ = ["FRF_UNITS", "frf_unit", "plot_cmif", "plot_coherence", "plot_frf_overlay", "plot_frfs", "plot_mif",
           "plot_stabilization"]

#: the SI unit of each FRF kind (what |H| and the CMIF singular values are in)
FRF_UNITS = {"accelerance": "m/s²/N", "mobility": "m/s/N", "receptance": "m/N", "transmissibility": "-"}


def frf_unit(kind: str | None) -> str:
    """'accelerance' -> 'm/s²/N' (the kind itself when it has no known unit)."""
    return FRF_UNITS.get(str(kind), str(kind))

_STYLE = {  # status -> (marker, colour, label)
    "o": ("o", "0.7", "new"),
    "f": ("x", "tab:orange", "stable f"),
    "d": ("d", "tab:purple", "stable f, damping"),
    "v": ("^", "tab:blue", "stable f, vector"),
    "s": ("s", "tab:green", "stable"),
}

#: colours of the rejected columns by reason (:class:`~emacorr.ema.selection.RejectedColumn`)
_REJECT_COLOURS = {"short": "0.6", "intermittent": "tab:olive", "unstable": "tab:brown", "damping": "tab:pink",
                   "low_confidence": "tab:cyan", "duplicate": "0.3", "shadow": "magenta", "out_of_band": "k",
                   "mpc": "sienna", "weak": "gold"}
_SPARE_COLOURS = ("tab:gray", "tab:blue", "tab:green")


def plot_stabilization(stab, *, frequency_hz=None, curve=None, selected_hz=None, rejected=None, band_hz=None,
                       ax=None, title="Stabilization", unit: str | None = None):
    """Poles per model order (markers by status) over a background curve.

    ``stab`` a :class:`~emacorr.ema.stabilization.StabilizationResult`;
    ``frequency_hz`` / ``curve`` (n_f,) the background (first CMIF curve or a
    summed FRF), drawn on a log scale on a twin axis; ``selected_hz`` solid red
    vertical lines at the selected modes; ``rejected`` the rejected columns
    (:class:`~emacorr.ema.selection.RejectedColumn`): dashed lines from their onset order up,
    one colour and one legend entry (with the count) per reason; the legend sits below the axes; ``band_hz`` the reported band (shaded outside it
    when the fitted band is wider); ``unit`` the curve's unit (e.g. ``frf_unit(frf.kind)``).
    """
    ax = ax or new_ax((10, 5.5))
    if curve is not None:
        if frequency_hz is None or np.shape(curve) != np.shape(frequency_hz):
            raise DimensionError("plot_stabilization: curve and frequency_hz must have one shape")
        tw = ax.twinx()
        tw.semilogy(frequency_hz, np.abs(curve), color="0.3", lw=0.8)
        tw.set_ylabel(f"CMIF ({unit})" if unit else "CMIF / |H|")
        ax.set_zorder(tw.get_zorder() + 1)
        ax.patch.set_visible(False)
    for code, (marker, colour, label) in _STYLE.items():
        m = stab.status == code
        if np.any(m):
            ax.plot(stab.frequency_hz[m], stab.order[m], ls="", marker=marker, ms=4, mfc="none" if code == "o" else colour,
                    mec=colour, label=f"{label} ({int(m.sum())})")
    if selected_hz is not None:
        for k, f in enumerate(np.atleast_1d(selected_hz)):
            ax.axvline(float(f), color="tab:red", lw=1.0, alpha=0.7, label="selected mode" if k == 0 else None)
    if rejected:
        top = float(np.max(stab.order)) if len(stab.order) else 1.0
        by_reason: dict[str, list] = {}
        for r in sorted(rejected, key=lambda r: r.frequency_hz):
            by_reason.setdefault(r.reason, []).append(r)
        # one colour and one legend entry per reason (with its count): no per-column text, which
        # overlaps into illegible labels when there are many columns
        for k, (reason, cols) in enumerate(sorted(by_reason.items())):
            colour = _REJECT_COLOURS.get(reason, _SPARE_COLOURS[k % len(_SPARE_COLOURS)])
            for j, r in enumerate(cols):
                ax.plot([r.frequency_hz, r.frequency_hz], [r.onset_order, top], color=colour, ls="--", lw=0.8,
                        label=f"rejected: {reason} ({len(cols)})" if j == 0 else None)
    if band_hz is not None:
        for a, b in ((stab.f_lo_hz, band_hz[0]), (band_hz[1], stab.f_hi_hz)):
            if b > a:
                ax.axvspan(a, b, color="0.9", zorder=0)
    ax.set_xlim(stab.f_lo_hz, stab.f_hi_hz)
    ax.set_xlabel("frequency (Hz)")
    ax.set_ylabel("model order")
    ax.set_title(title)
    # below the axes (under the x label), so that it covers neither the guard zones nor the poles
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, 0.0), borderaxespad=5.0, ncol=4, fontsize=7, framealpha=0.8)
    return ax


def plot_cmif(frequency_hz, cmif_values, *, selected_hz=None, ax=None, title="CMIF", unit: str | None = None):
    """Singular-value curves (n_sv, n_f) on a log scale; ``unit`` that of the FRFs (``frf_unit(kind)``)."""
    cm = np.atleast_2d(np.asarray(cmif_values))
    f = np.asarray(frequency_hz)
    if cm.shape[1] != f.shape[0]:
        raise DimensionError(f"plot_cmif: {cm.shape[1]} values per curve for {f.shape[0]} lines")
    ax = ax or new_ax((9, 4.5))
    for k, row in enumerate(cm):
        ax.semilogy(f, row, lw=1.0, label=f"singular value {k + 1}")
    if selected_hz is not None:
        for fs in np.atleast_1d(selected_hz):
            ax.axvline(float(fs), color="tab:red", lw=0.8, alpha=0.6)
    ax.set_xlabel("frequency (Hz)")
    ax.set_ylabel(f"CMIF: singular values of H ({unit})" if unit else "CMIF: singular values of H")
    ax.set_title(title)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7)
    return ax


def plot_mif(frequency_hz, mif_values, *, ax=None, title="MIF"):
    """Real mode indicator function per reference (minima mark modes)."""
    m = np.atleast_2d(np.asarray(mif_values))
    ax = ax or new_ax((9, 4))
    for k, row in enumerate(m):
        ax.plot(frequency_hz, row, lw=1.0, label=f"reference {k + 1}")
    ax.set_ylim(0, 1.05)
    ax.set_xlabel("frequency (Hz)")
    ax.set_ylabel("MIF (-)")
    ax.set_title(title)
    ax.legend(fontsize=7)
    return ax


def plot_frf_overlay(frf, synthesised, *, pairs=None, max_curves: int = 4, ax=None, title="Measured and synthesised FRFs"):
    """|H| of measured (solid) and synthesised (dashed) FRFs.

    ``synthesised`` (n_o, n_i, n_f) on ``frf``'s axis; ``pairs`` (response
    index, reference index) to draw, default the ``max_curves`` largest FRFs.
    """
    syn = np.asarray(synthesised)
    if syn.shape != frf.data.shape:
        raise DimensionError(f"plot_frf_overlay: synthesised shape {syn.shape}, measured {frf.data.shape}")
    if pairs is None:
        energy = np.sum(np.abs(frf.data) ** 2, axis=2).ravel()
        pick = np.argsort(energy, kind="stable")[::-1][:max_curves]
        pairs = [divmod(int(k), frf.shape[1]) for k in pick]
    if not pairs:
        raise ParameterError("plot_frf_overlay: no FRF to draw")
    ax = ax or new_ax((9, 4.5))
    rl, fl = frf.responses.labels(), frf.references.labels()
    for o, i in pairs:
        line = ax.semilogy(frf.frequency_hz, np.abs(frf.data[o, i]), lw=1.0, label=f"{rl[o]} / {fl[i]}")[0]
        ax.semilogy(frf.frequency_hz, np.abs(syn[o, i]), ls="--", lw=1.0, color=line.get_color())
    ax.set_xlabel("frequency (Hz)")
    ax.set_ylabel(f"|H|, {frf.kind} ({frf_unit(frf.kind)})")
    ax.set_title(title + " (dashed: synthesised)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7)
    return ax


def plot_coherence(frf, *, pairs=None, ax=None, title="Coherence"):
    """Coherence of the FRFs (needs ``frf.coherence``)."""
    if frf.coherence is None:
        raise ParameterError(f"plot_coherence: {frf.name or 'the FRF set'} carries no coherence")
    ax = ax or new_ax((9, 3.5))
    if pairs is None:
        pairs = [(o, i) for o in range(min(frf.shape[0], 4)) for i in range(frf.shape[1])]
    rl, fl = frf.responses.labels(), frf.references.labels()
    for o, i in pairs:
        ax.plot(frf.frequency_hz, frf.coherence[o, i], lw=1.0, label=f"{rl[o]} / {fl[i]}")
    ax.set_ylim(0, 1.05)
    ax.set_xlabel("frequency (Hz)")
    ax.set_ylabel("coherence (-)")
    ax.set_title(title)
    ax.legend(fontsize=7)
    return ax


def plot_frfs(frf, *, ax=None, max_curves: int = 400, title="Measured FRFs"):
    """|H| of every FRF (thin grey, at most ``max_curves``) and their RMS over the set (bold).

    The RMS curve ``sqrt(mean |H|^2)`` over all response/reference pairs shows every mode
    the set sees, whichever DOF it moves.
    """
    if frf.n_lines == 0:
        raise ParameterError("plot_frfs: the FRF set has no lines")
    ax = ax or new_ax((9, 4.0))
    f = frf.frequency_hz
    mag = np.abs(frf.data).reshape(-1, frf.n_lines)
    step = max(1, len(mag) // max_curves)
    for row in mag[::step]:
        ax.semilogy(f, np.maximum(row, np.finfo(float).tiny), lw=0.4, color="0.75")
    ax.semilogy(f, np.sqrt(np.mean(mag**2, axis=0)), lw=1.6, color="tab:blue", label=f"RMS of {len(mag)} FRFs")
    ax.set_xlabel("frequency (Hz)")
    ax.set_ylabel(f"|H|, {frf.kind} ({frf_unit(frf.kind)})")
    ax.set_title(title)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    return ax
