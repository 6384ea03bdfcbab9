"""A study at zero load torque: the dynamic factor is undefined (null), and the report still renders.

Oracle: the definition DF = max dynamic / static mesh force, undefined at zero static force
(docs/sim.md: "null in --json, blank in summary.csv"); issue #17 item f (a ``f"{x:.3f}"`` on None
crashed the report).  Cheap: the session's small study is copied with its cache and only the rig's
load torque changed, so only the simulate and report stages rerun.
"""

from __future__ import annotations

import json
import shutil

from ._util import last_run, run_cli


def test_zero_torque_simulate_and_report(clean_run, tmp_path):
    study, _out, _ = clean_run
    work = tmp_path / "study"
    shutil.copytree(study.parent, work)
    rig = work / "rig_fast.toml"
    text = rig.read_text()
    assert text.count("load_torque_nm = 71.77") == 1
    rig.write_text(text.replace("load_torque_nm = 71.77", "load_torque_nm = 0.0"))
    r = run_cli("study", work / "study.toml", "--out", work / "out", "--json")
    d = json.loads(r.stdout)
    ran = last_run(work / "out")
    assert ran["simulate"] == "ran" and ran["report"] == "ran" and ran["fit"] == "cached"
    sim = d["stages"]["simulate"]["summary"]
    assert sim["dynamic_factor"] == [None, None]
    html = (work / "out" / "report.html").read_text(encoding="utf-8")
    assert "Dynamic factor" in html
    assert "Casing acceleration at 1, 2 and 3 x the mesh frequency against speed" in html  # the mesh-order plot
    assert "Speed against frequency, acc_top" in html  # the colour map
    # the copied cache also holds the loaded run's simulate entry: take the one just made
    newest = max((work / "out" / "cache").glob("simulate-*/summary.csv"), key=lambda p: p.stat().st_mtime_ns)
    summary = newest.read_text().splitlines()
    i = summary[0].split(",").index("dynamic_factor_1")
    assert [row.split(",")[i] for row in summary[1:]] == ["", ""]
