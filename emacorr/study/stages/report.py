"""Stage ``report``: one self-contained ``report.html`` + Table 2 as CSV, Markdown and LaTeX.

Reads every earlier entry (``depends = ("*",)``), asks each stage for its report sections and
renders them with :func:`emacorr.report.html.write_report` (jinja2 + pandas tables + base64 PNG).
Entry: ``report.html``, ``table2.csv``, ``table2.md``, ``table2.tex`` (all exported).
"""

from __future__ import annotations

from ..schema import Option
from ..stage import Stage

PICTURES = ("geometry", "frf", "coherence", "stabilization", "reconstruction", "fe_mesh", "mac", "frequencies",
            "shapes", "mesh_amplitude", "waterfall", "dynamic_factor", "orbits", "operating")

REPORT = (
    Option("title", "str", "Gearbox housing study", "", "title of report.html"),
    Option("subtitle", "str", "", "", "a line under the title (e.g. the test and the model)"),
    Option("pictures", "strs", list(PICTURES), "", "which kinds of pictures the report shows", choices=PICTURES),
)


def _versions() -> list[tuple[str, str]]:
    import contextlib
    import platform
    from importlib import metadata

    from ... import __version__

    out = [("emacorr", __version__), ("python", platform.python_version())]
    for name in ("numpy", "scipy", "pandas", "matplotlib", "pyvista", "vtk", "pyuff", "pyfe3d", "jinja2"):
        with contextlib.suppress(metadata.PackageNotFoundError):
            out.append((name, metadata.version(name)))
    return out


def inputs_table(study):
    """Every input file of the study with its SHA-256 (files named by options, and bundled defaults)."""
    from pathlib import Path

    import pandas as pd

    from .. import stages
    from ..cache import file_sha256

    rows = []
    for st in stages.all_stages():
        for sec in st.sections:
            for k, v in study.options[sec].items():
                for p in (v if isinstance(v, list) else [v]):
                    if isinstance(p, Path):
                        rows.append((f"{sec}.{k}", str(p), p.stat().st_size, file_sha256(p)))
        if st.inputs is not None:
            for p in st.inputs(study):
                rows.append((f"{st.name} (implicit)", str(p), p.stat().st_size, file_sha256(p)))
    return pd.DataFrame(rows, columns=["key", "file", "bytes", "sha256"])


def _options_table(study):
    import pandas as pd

    from .. import stages

    rows = []
    for st in stages.all_stages():
        for sec, opts in st.sections.items():
            for o in opts:
                v = study.options[sec][o.key]
                given = study.given(sec, o.key)
                rows.append((f"{sec}.{o.key}", _show(v), o.unit, "study file" if given else "default"))
    return pd.DataFrame(rows, columns=["key", "value", "unit", "from"])


def _show(v) -> str:
    from pathlib import Path

    if v is None:
        return "-"
    if isinstance(v, Path):
        return v.name
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_show(x) for x in v) + "]"
    return str(v)


def _glance(entries):
    """The answer first: Table 2, the reduced set and the largest simulated responses, two pictures."""
    import pandas as pd

    from ...report.html import Section, Table
    from ._common import figures_of

    if "correlate" not in entries:
        return None
    facts = []
    if "fit" in entries:
        facts.append(("identified test modes", str(len(entries["fit"].summary["modes"]))))
    if "fe" in entries:
        facts.append(("FE modes in the band", str(len(entries["fe"].summary["modes"]))))
    c = entries["correlate"].summary
    d = [p["diff_pct"] for p in c["pairs"]]
    facts.append(("pairs (Table 2)", f"{len(c['pairs'])}, frequency difference {min(d):+.1f} to {max(d):+.1f} %"))
    if "select" in entries:
        s = entries["select"].summary
        facts.append(("reduced casing mode set", f"{s['n_selected']} of {s['n_fe_modes']} FE modes: "
                      + ", ".join(str(m["fe_mode"]) for m in s["selected"])))
    figs = figures_of(entries["correlate"], ["frequencies.png"], captions={"frequencies.png": "FE against test"},
                      group="frequencies")
    if "simulate" in entries:
        m = entries["simulate"].summary
        best = []
        for name in m["sensors"]:
            a = m["mesh_amplitude"][name]
            k = max(range(len(a)), key=a.__getitem__)
            best.append(f"{name} {a[k]:.3g} m/s² at {m['speeds_rpm'][k]:g} rpm")
        facts.append(("largest mesh-frequency response", "; ".join(best)))
        figs += figures_of(entries["simulate"], ["mesh_orders.png"],
                           captions={"mesh_orders.png": "Mesh-order amplitude against speed, per sensor"},
                           group="mesh_amplitude")
    t2 = pd.read_csv(entries["correlate"].path("table2.csv"))
    return Section("glance", "Results at a glance", facts=tuple(facts),
                   tables=(Table("Table 2: natural frequencies, test against FE", t2, id="table2-glance"),),
                   figures=tuple(figs), layout="side")


def run(ctx) -> dict:
    import shutil
    import time

    import pandas as pd

    from ... import __version__
    from ...report.html import Section, Table, write_report
    from .. import stages

    study = ctx.study
    o = ctx.options("report")
    entries = ctx.upstream
    opts = _options_table(study)
    runs = pd.DataFrame([(name, e.manifest.get("created", ""), f"{e.manifest.get('elapsed_s', 0.0):.1f}", e.key[:16])
                         for name, e in entries.items()],
                        columns=["stage", "computed", "took (s)", "cache key"])
    run_info = Section("run", "What was run", facts=(("study file", str(study.path)),
                                                      ("made", time.strftime("%Y-%m-%d %H:%M:%S %Z")),
                                                      *_versions()),
                       tables=(Table("Inputs", inputs_table(study), formatted=False, align="left",
                                     caption="Every file the study read, with its SHA-256."),
                               Table("Stages", runs, formatted=False, align="left",
                                     caption="When each stage's result was computed (results of earlier runs are "
                                             "reused from the cache when nothing they depend on changed)."),
                               Table("Options set in the study file", opts[opts["from"] == "study file"]
                                     .drop(columns="from"), formatted=False, align="left"),
                               Table("All options, with the defaults", opts, formatted=False, align="left",
                                     collapsed=True)))
    sections = [s for s in (_glance(entries),) if s is not None] + [run_info]
    for st in stages.all_stages():
        if st.name in entries and st.report is not None:
            sections += st.report(entries[st.name], study, entries)
    meta = {"emacorr": __version__, "date": time.strftime("%Y-%m-%d %H:%M"), "study": study.path.name,
            "subtitle": o["subtitle"]}
    write_report(ctx.out / "report.html", o["title"], sections, meta=meta, pictures=set(o["pictures"]))
    written = ["report.html"]
    if "correlate" in entries:
        for ext in ("csv", "md", "tex"):
            shutil.copyfile(entries["correlate"].path(f"table2.{ext}"), ctx.out / f"table2.{ext}")
            written.append(f"table2.{ext}")
    return {"report": "report.html", "sections": [s.id for s in sections], "files": written}


STAGE = Stage(name="report", title="HTML report", sections={"report": REPORT}, depends=("*",), run=run,
              exports={"report.html": "report.html", "table2.csv": "table2.csv", "table2.md": "table2.md",
                       "table2.tex": "table2.tex"})
