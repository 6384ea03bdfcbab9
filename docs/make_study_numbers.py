"""Write docs/data/study_numbers.json: every number README.md and docs/*.md quote from the bundled study.

    .venv/bin/python docs/make_study_numbers.py                      # runs the study (minutes)
    .venv/bin/python docs/make_study_numbers.py --study-json S.json  # from `emacorr study ... --json` output
    .venv/bin/python docs/make_study_numbers.py --api-only           # only the identification, Table 2,
                                                                     # selection and MAC numbers (about 1 min)

The numbers are kept as the strings the docs print (rounded as there).  tests/e2e/test_docs_numbers.py
checks that the docs quote exactly these strings, and tests/e2e/test_readme.py (identification,
Table 2, selection, MAC of real and complex shapes) and the slow simulation check in
test_docs_numbers.py that the code still gives them.  After a change that moves a number: rerun
this script, then fix the docs the test names.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "docs" / "data" / "study_numbers.json"
STUDY = ROOT / "measurements" / "nasa_rig_study.toml"


def _and(items) -> str:
    """['a'] -> 'a', ['a', 'b'] -> 'a and b', ['a', 'b', 'c'] -> 'a, b and c' (as the docs write lists)."""
    items = [str(x) for x in items]
    return " and ".join([", ".join(items[:-1]), items[-1]]) if len(items) > 1 else "".join(items)


def _pct(x: float) -> str:
    return f"{x:+.1f}"


def numbers_from_study(s: dict, mac_matrix=None) -> dict:
    """The quoted numbers from the study's ``--json`` stage summaries (``s["stages"]``)."""
    st = s["stages"]
    fit, fe, cor, sel, sim = (st[k]["summary"] for k in ("fit", "fe", "correlate", "select", "simulate"))
    pairs = cor["pairs"]
    p1 = pairs[0]
    d = [p["diff_pct"] for p in pairs]
    kept = [m["fe_mode"] for m in sel["selected"]]
    paired_fe = {p["fe_mode"]: p for p in pairs}
    left_out = [j for j in sorted(paired_fe) if j not in kept]
    n = {
        "n_test_modes": str(len(fit["modes"])),
        "reconstruction_error_pct": f"{100 * fit['reconstruction_error']:.1f}",
        "n_fe_modes": str(len(fe["modes"])),
        "fe_nodes": str(fe["n_nodes"]),
        "fe_elements": str(fe["n_elements"]),
        "n_pairs": str(len(pairs)),
        "table2_first_row": f"{p1['test_mode']} | {p1['test_hz']:.1f} | {p1['fe_mode']} | {p1['fe_hz']:.1f} | "
                            f"{p1['diff_pct']:.1f} | {p1['mac']:.3f}",
        "test1_hz": f"{p1['test_hz']:.1f}", "fe1_hz": f"{p1['fe_hz']:.1f}", "diff1_pct": f"{abs(p1['diff_pct']):.1f}",
        "diff_min_pct": _pct(min(d)).lstrip("+"), "diff_max_pct": _pct(max(d)),
        "unpaired_test": _and(cor["unpaired_test"]),
        "unpaired_fe": ", ".join(str(j) for j in cor["unpaired_fe"]),
        "n_selected": str(sel["n_selected"]),
        "selected_fe_modes": ", ".join(str(j) for j in kept),
        "left_out_paired": _and(f"FE {j} ({paired_fe[j]['diff_pct']:.1f} %)" for j in left_out),
    }
    # the pair of the largest frequency difference (the docs name it)
    pw = max(pairs, key=lambda p: abs(p["diff_pct"]))
    n["worst_test"] = str(pw["test_mode"])
    n["worst_test_hz"] = f"{pw['test_hz']:.1f}"
    n["worst_fe"] = str(pw["fe_mode"])
    n["worst_fe_hz"] = f"{pw['fe_hz']:.1f}"
    n["worst_mac"] = f"{pw['mac']:.2f}"
    if mac_matrix is not None:
        fe_hz = [m["frequency_hz"] for m in fe["modes"]]
        # FE modes that do not move the test DOFs: their MAC column is left at zero (docs/correlate.md)
        zero = [j for j in range(len(fe_hz)) if not any(row[j] for row in mac_matrix)]
        n["invisible_fe"] = _and(f"{j + 1} ({fe_hz[j]:.1f} Hz)" for j in zero)
    rpm = sim["speeds_rpm"]
    for name in sim["sensors"]:
        a = sim["mesh_amplitude"][name]
        k = max(range(len(a)), key=a.__getitem__)
        n[f"peak_{name}_m_s2"] = f"{a[k]:.1f}"
        n[f"peak_{name}_rpm"] = f"{rpm[k]:g}"
        n[f"peak_{name}_mesh_hz"] = f"{sim['mesh_frequency_hz'][k]:.0f}"
    df = [x for x in sim["dynamic_factor"] if x is not None]
    n["dynamic_factor_range"] = f"{min(df):.2f}-{max(df):.2f}" if df else "undefined"
    n["n_speeds"] = str(len(rpm))
    n["speed_range"] = f"{min(rpm):g}-{max(rpm):g}"
    return n


def api_numbers() -> dict:
    """The numbers the README's Python chain gives (fit, housing FE, correlate, the paper's selection rule):
    identification, Table 2, selection, and test mode 2 against FE mode 2 with the MAC of real and of
    complex shapes.  The study runs the same library calls, so these equal its numbers."""
    import emacorr.io
    from emacorr.correlate import correlate
    from emacorr.ema import fit
    from emacorr.fe import housing_modes
    from emacorr.select import choose_modes

    data = ROOT / "measurements" / "data"
    test = emacorr.io.read_many([data / "housing_test_frf.uff", data / "housing_test_geometry.uff"])
    r = fit(test.frf, band_hz=(400, 3000), max_order=90)
    fe, fg = housing_modes(None, f_lo_hz=0.0, f_hi_hz=3000.0)
    c = correlate(r.modes, fe, test_geometry=test.geometry, fe_geometry=fg)
    t2 = c.table2()
    row = t2.iloc[0]
    sel = choose_modes(fe, c.pairing, freq_tol_pct=5.0, min_mac=0.6)
    out = {
        "n_test_modes": str(len(r.modes)),
        "reconstruction_error_pct": f"{100 * r.reconstruction.overall:.1f}",
        "n_pairs": str(len(t2)),
        "table2_first_row": f"{int(row['Test mode'])} | {row['Experimental (Hz)']:.1f} | {int(row['FE mode'])} | "
                            f"{row['Analytical (Hz)']:.1f} | {row['Difference (%)']:.1f} | {row[c.mac_label]:.3f}",
        "diff_min_pct": f"{t2['Difference (%)'].min():.1f}", "diff_max_pct": f"{t2['Difference (%)'].max():+.1f}",
        "unpaired_test": _and(int(i) + 1 for i in c.pairing.unpaired_test),
        "unpaired_fe": ", ".join(str(int(j) + 1) for j in c.pairing.unpaired_fe),
        "n_selected": str(len(sel)),
        "selected_fe_modes": ", ".join(str(m["fe_mode"]) for m in sel.to_dict()["selected"]),
        "mac_test2_real": f"{c.mac[1, 1]:.3f}",
    }
    cc = correlate(r.modes, fe, test_geometry=test.geometry, fe_geometry=fg, shapes="complex")
    out["mac_test2_complex"] = f"{cc.mac[1, 1]:.3f}"
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--study-json", help="the --json output of `emacorr study measurements/nasa_rig_study.toml`")
    ap.add_argument("--study-out", help="that study's --out folder (for the MAC matrix of the correlate entry)")
    ap.add_argument("--api-only", action="store_true",
                    help="recompute only the numbers of the README's API chain; keep the others (simulation) as they are")
    a = ap.parse_args(argv)
    if a.api_only:
        n = json.loads(OUT.read_text())["numbers"]
        n.update(api_numbers())
    else:
        if a.study_json:
            s = json.loads(Path(a.study_json).read_text())
            out_dir = Path(a.study_out) if a.study_out else None
        else:
            out_dir = Path(tempfile.mkdtemp(prefix="emacorr-study-"))
            r = subprocess.run([sys.executable, "-m", "emacorr", "study", str(STUDY), "--out", str(out_dir), "--json"],
                               capture_output=True, text=True, check=True)
            s = json.loads(r.stdout)
        mac = None
        if out_dir is not None:
            import numpy as np

            entries = sorted((out_dir / "cache").glob("correlate-*/pairing.npz"), key=lambda p: p.stat().st_mtime_ns)
            if entries:
                with np.load(entries[-1]) as z:
                    mac = z["mac_matrix"].tolist()
        n = numbers_from_study(s, mac)
        n.update(api_numbers())
    OUT.parent.mkdir(exist_ok=True)
    OUT.write_text(json.dumps({"generated_by": "docs/make_study_numbers.py", "study": "measurements/nasa_rig_study.toml",
                               "numbers": dict(sorted(n.items()))}, indent=1) + "\n")
    print(f"wrote {OUT.relative_to(ROOT)} ({len(n)} numbers)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
