"""emacorr.report: tables (pandas), figures (matplotlib) and 3-D pictures (pyvista).

Plot functions take data and an optional ``ax`` (or plotter), return it and never call
``show()``.  The names below are loaded on first use, so ``import emacorr.report`` does not
import matplotlib or pyvista.

========================  =============================================================
module                    functions
========================  =============================================================
``tables``                Table 2 and other tables as CSV / Markdown / LaTeX / HTML
``correlation_plots``     MAC matrix, FE-against-test frequency plot, before/after-update differences
``shapes3d``              test wireframe beside FE surface, PNG and animated GIF
``ema_plots``             stabilization chart, CMIF/MIF, FRF overlay, coherence
``gear_plots``            mesh stiffness over a mesh cycle, static transmission error
``sim_plots``             waterfall with mesh-order lines, spectra, orbits, dynamic factor
``html``                  the self-contained HTML report (jinja2 template, pandas tables, base64 PNG)
========================  =============================================================
"""

from __future__ import annotations

import importlib

_WHERE = {
    "tables": ("format_table", "to_markdown", "to_latex", "to_html", "to_csv", "write_tables", "TABLE_FORMATS"),
    "correlation_plots": ("plot_mac", "plot_frequencies", "plot_update_differences", "save_figure"),
    "shapes3d": ("node_displacements", "plot_mode_pair", "write_pair_png", "write_pair_gif", "mode_mesh",
                 "write_geometry_png"),
    "ema_plots": ("plot_stabilization", "plot_cmif", "plot_mif", "plot_frf_overlay", "plot_coherence", "plot_frfs"),
    "html": ("Figure", "Section", "Table", "render_report", "write_report"),
    "gear_plots": ("plot_mesh_stiffness", "plot_static_te"),
    "sim_plots": ("plot_waterfall", "plot_spectrum", "plot_orbits", "plot_dynamic_factor", "plot_mesh_amplitude",
                  "plot_speed_map", "plot_mesh_orders"),
}
_MODULE_OF = {name: mod for mod, names in _WHERE.items() for name in names}

__all__ = sorted(_MODULE_OF)


def __getattr__(name: str):
    mod = _MODULE_OF.get(name)
    if mod is None:
        raise AttributeError(f"module 'emacorr.report' has no attribute {name!r}")
    return getattr(importlib.import_module(f"{__name__}.{mod}"), name)


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
