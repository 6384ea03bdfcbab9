"""Gear-mesh figures (matplotlib): mesh stiffness over a mesh cycle, static transmission error.

Each function takes data and an optional ``ax``, draws, and returns the ax; nothing calls
``show()``.  Without an ax a new :class:`matplotlib.figure.Figure` is made (no pyplot).
Save with :func:`emacorr.report.correlation_plots.save_figure` (atomic).
"""

from __future__ import annotations

import numpy as np

from ..errors import ParameterError
from ._figure import new_ax

__all__ = ["plot_mesh_stiffness", "plot_static_te"]


def plot_mesh_stiffness(table, *, ax=None, label: str | None = None, pairs: bool = True, title: str = "Mesh stiffness"):
    """Mesh stiffness (sum over pairs) and, with ``pairs``, each tooth pair over one mesh cycle.

    ``table`` a :class:`emacorr.sim.gear.MeshTable`; x axis: mesh position s (cycles), y: N/m.
    """
    if not hasattr(table, "k_pairs_n_per_m") or not hasattr(table, "s"):
        raise ParameterError(f"plot_mesh_stiffness: table: expected a MeshTable, found {type(table).__name__}")
    ax = ax if ax is not None else new_ax((6.4, 3.6))
    s = np.asarray(table.s)
    k = np.asarray(table.k_pairs_n_per_m)
    name = label or table.spec.stiffness_model
    line = ax.plot(s, k.sum(axis=1), lw=2, label=f"{name}: mesh (mean {table.k_mean_n_per_m:.3g} N/m)")[0]
    if pairs:
        for j in range(k.shape[1]):
            kj = np.where(k[:, j] > 0, k[:, j], np.nan)
            ax.plot(s, kj, lw=1, ls="--", color=line.get_color(), alpha=0.6)
    ax.set_xlabel("mesh position s (mesh cycles)")
    ax.set_ylabel("stiffness (N/m)")
    ax.set_xlim(0, 1)
    ax.set_title(title)
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best", fontsize="small")
    return ax


def plot_static_te(ste, *, ax=None, label: str | None = None, title: str = "Static transmission error"):
    """STE (um, along the line of action) over one mesh cycle; ``ste`` a :class:`StaticTE`."""
    if not hasattr(ste, "delta_m") or not hasattr(ste, "harmonic_amplitudes_m"):
        raise ParameterError(f"plot_static_te: ste: expected a StaticTE, found {type(ste).__name__}")
    ax = ax if ax is not None else new_ax((6.4, 3.6))
    d = np.asarray(ste.delta_m) * 1e6
    lab = label or f"{ste.torque_nm:g} N m"
    lab += f": p-p {ste.peak_to_peak_m * 1e6:.2f} µm, 1st harmonic {ste.harmonic_amplitudes_m[0] * 1e6:.2f} µm"
    ax.plot(np.asarray(ste.s), d, lw=1.5, label=lab)
    ax.set_xlabel("mesh position s (mesh cycles)")
    ax.set_ylabel("STE (µm)")
    ax.set_xlim(0, 1)
    ax.set_title(title)
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best", fontsize="small")
    return ax
