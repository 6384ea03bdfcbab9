"""Correlation figures (matplotlib): the MAC matrix and FE-against-test frequencies.

Each function takes data and an optional ``ax``, draws, and returns the ax;
nothing calls ``show()``.  Without an ax a new :class:`matplotlib.figure.Figure`
is made (no pyplot, so no GUI backend is touched).  :func:`save_figure` writes
a figure atomically.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np

from .._atomic import atomic_path
from ..errors import DimensionError, ParameterError
from ._figure import new_ax

__all__ = ["plot_frequencies", "plot_mac", "plot_update_differences", "save_figure"]


def plot_mac(
    mac_matrix,
    *,
    test_hz: Sequence[float] | None = None,
    fe_hz: Sequence[float] | None = None,
    pairs: Sequence[tuple[int, int]] | None = None,
    annotate: bool | None = None,
    ax=None,
    title: str = "MAC",
):
    """MAC matrix as an image (rows test modes, columns FE modes), values 0..1.

    ``pairs`` (0-based (test, fe) index pairs) are outlined; ``annotate``
    prints the values (default: when the matrix is at most 20 x 30).
    """
    M = np.asarray(mac_matrix, dtype=float)
    if M.ndim != 2 or M.size == 0:
        raise DimensionError(f"plot_mac: expected a non-empty 2-D MAC matrix, found shape {M.shape}")
    if not np.all(np.isfinite(M)):
        raise ParameterError("plot_mac: the MAC matrix holds NaN or inf")
    if ax is None:
        ax = new_ax((max(4.0, 0.45 * M.shape[1] + 2.0), max(3.5, 0.4 * M.shape[0] + 1.5)))
    im = ax.imshow(M, vmin=0.0, vmax=1.0, cmap="viridis", origin="upper", aspect="auto", interpolation="nearest")
    ax.figure.colorbar(im, ax=ax, label="MAC")
    nt, nf = M.shape

    def labels(n, hz):
        return [f"{i + 1}" if hz is None else f"{i + 1}\n{hz[i]:.0f}" for i in range(n)]

    ax.set_yticks(range(nt), labels(nt, test_hz), fontsize=7)
    ax.set_xticks(range(nf), labels(nf, fe_hz), fontsize=7)
    ax.set_ylabel("test mode" + ("" if test_hz is None else " / Hz"))
    ax.set_xlabel("FE mode" + ("" if fe_hz is None else " / Hz"))
    if annotate is None:
        annotate = nt <= 20 and nf <= 30
    if annotate:
        for (i, j), val in np.ndenumerate(M):
            if val >= 0.05:
                ax.text(j, i, f"{val:.2f}", ha="center", va="center", fontsize=6, color="w" if val < 0.6 else "k")
    if pairs:
        from matplotlib.patches import Rectangle

        for i, j in pairs:
            ax.add_patch(Rectangle((j - 0.5, i - 0.5), 1, 1, fill=False, edgecolor="red", linewidth=1.5))
    ax.set_title(title)
    return ax


def plot_frequencies(
    test_hz,
    fe_hz,
    *,
    band_pct: float = 5.0,
    labels: Sequence[str] | None = None,
    mac=None,
    ax=None,
    title: str = "FE against test natural frequencies",
):
    """Paired frequencies: FE (y) against test (x), the line y = x and a +-``band_pct`` % band."""
    t = np.asarray(test_hz, dtype=float).reshape(-1)
    f = np.asarray(fe_hz, dtype=float).reshape(-1)
    if t.shape != f.shape:
        raise DimensionError(f"plot_frequencies: {len(t)} test but {len(f)} FE frequencies")
    if t.size == 0:
        raise ParameterError("plot_frequencies: no pairs to plot")
    if not (np.all(np.isfinite(t)) and np.all(np.isfinite(f))):
        raise ParameterError("plot_frequencies: frequencies hold NaN or inf")
    if band_pct < 0:
        raise ParameterError(f"plot_frequencies: band_pct must be >= 0, found {band_pct}")
    if ax is None:
        ax = new_ax((5.5, 5.0))
    hi = 1.08 * max(t.max(), f.max())
    x = np.array([0.0, hi])
    b = band_pct / 100.0
    ax.fill_between(x, (1 - b) * x, (1 + b) * x, color="tab:blue", alpha=0.15, label=f"±{band_pct:g} %")
    ax.plot(x, x, color="k", lw=0.8, label="FE = test")
    if mac is None:
        ax.plot(t, f, "o", color="tab:red", label="pairs")
    else:
        sc = ax.scatter(t, f, c=np.asarray(mac, float), vmin=0, vmax=1, cmap="viridis", edgecolors="k", zorder=3, label="pairs")
        ax.figure.colorbar(sc, ax=ax, label="MAC")
    for i, (a, c) in enumerate(zip(t, f)):
        ax.annotate(labels[i] if labels is not None else str(i + 1), (a, c), textcoords="offset points",
                    xytext=(4, -10), fontsize=7)
    ax.set_xlim(0, hi)
    ax.set_ylim(0, hi)
    ax.set_aspect("equal")
    ax.set_xlabel("test frequency / Hz")
    ax.set_ylabel("FE frequency / Hz")
    ax.grid(True, lw=0.3)
    ax.legend(loc="upper left", fontsize=8)
    ax.set_title(title)
    return ax


def plot_update_differences(labels: Sequence[str], before_pct, after_pct, *, band_pct: float = 1.0, ax=None,
                            title: str = "Frequency differences before and after updating"):
    """Paired-mode frequency differences (FE - test)/test in % before and after model updating,
    one pair of bars per test mode (``labels``), with a +-``band_pct`` % band."""
    b = np.asarray(before_pct, dtype=float).reshape(-1)
    a = np.asarray(after_pct, dtype=float).reshape(-1)
    if not (len(b) == len(a) == len(labels)):
        raise DimensionError(f"plot_update_differences: {len(labels)} labels, {len(b)} before, {len(a)} after")
    if b.size == 0:
        raise ParameterError("plot_update_differences: no pairs to plot")
    if not (np.all(np.isfinite(b)) and np.all(np.isfinite(a))):
        raise ParameterError("plot_update_differences: differences hold NaN or inf")
    if ax is None:
        ax = new_ax((max(5.0, 0.35 * len(b) + 2.0), 3.8))
    x = np.arange(len(b))
    ax.axhspan(-band_pct, band_pct, color="tab:green", alpha=0.15, label=f"±{band_pct:g} %")
    ax.bar(x - 0.2, b, width=0.4, color="tab:gray", label="before")
    ax.bar(x + 0.2, a, width=0.4, color="tab:blue", label="after")
    ax.axhline(0.0, color="k", lw=0.6)
    ax.set_xticks(x, list(labels), rotation=90, fontsize=7)
    ax.set_xlabel("test mode")
    ax.set_ylabel("(FE - test) / test / %")
    ax.grid(True, axis="y", lw=0.3)
    ax.legend(fontsize=8)
    ax.set_title(title)
    return ax


def save_figure(fig_or_ax, path: str | Path, *, dpi: int = 120) -> Path:
    """Save a figure (or an ax's figure) atomically; the extension picks the format."""
    fig = getattr(fig_or_ax, "figure", fig_or_ax)
    p = Path(path)
    with atomic_path(p) as tmp:
        fig.savefig(tmp, dpi=dpi)
    return p
