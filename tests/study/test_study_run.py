"""`emacorr study` end to end on the small study: the JSON shape of issue #11, the stage summaries
equal the sub-commands' own JSON (same library calls, FE solved once), and the cache.

Oracles: the sub-commands themselves (`emacorr fit --json`, `emacorr fe housing --json` on the
same inputs), the issue's JSON shape, and the stage log (what ran, not how long it took).
"""

from __future__ import annotations

import json
import shutil

import numpy as np
import pandas as pd
import pytest

from ._util import DATA, last_run, run_cli, stage_log

STAGES = ["frf", "fit", "fe", "correlate", "select", "simulate", "report"]
pytestmark = pytest.mark.slow


def test_json_shape(clean_run):
    _study, out, j = clean_run
    assert set(j) == {"stages", "report", "table2_csv", "written", "elapsed_s", "cache_pruned"}
    assert j["cache_pruned"] == []  # a first run has nothing older
    assert list(j["stages"]) == STAGES
    for name, s in j["stages"].items():
        assert set(s) == {"summary", "elapsed_s", "cached"}, name
        assert s["cached"] is False and s["elapsed_s"] >= 0
    assert j["report"] == str(out / "report.html") and (out / "report.html").is_file()
    assert j["table2_csv"] == str(out / "table2.csv")
    for name in ("table2.csv", "table2.md", "table2.tex", "test_modes.uff", "reduced_modes.uff"):
        assert (out / name).is_file(), name
        assert str(out / name) in j["written"]


def test_summaries_are_the_subcommands_json(clean_run):
    """The fit and FE stages give what `emacorr fit --json` / `emacorr fe housing --json` give."""
    _study, out, j = clean_run
    fit = json.loads(run_cli("fit", DATA / "housing_test_frf.uff", "--geometry", DATA / "housing_test_geometry.uff",
                             "--band", 300, 1700, "--max-order", 56, "--json").stdout)
    s = j["stages"]["fit"]["summary"]
    assert set(s) == set(fit) - {"written"}
    assert [m["frequency_hz"] for m in s["modes"]] == pytest.approx([m["frequency_hz"] for m in fit["modes"]], rel=1e-9)
    fe = json.loads(run_cli("fe", "housing", "--element-size", 0.02, "--band", 0, 1800, "--json").stdout)
    s = j["stages"]["fe"]["summary"]
    assert set(fe) - {"elapsed_s", "written"} <= set(s)
    assert s["n_nodes"] == fe["n_nodes"] and s["n_dof"] == fe["n_dof"]
    assert [m["frequency_hz"] for m in s["modes"]] == pytest.approx([m["frequency_hz"] for m in fe["modes"]], rel=1e-9)
    # Table 2 on disk is the correlate stage's pairs
    t2 = pd.read_csv(out / "table2.csv")
    pairs = j["stages"]["correlate"]["summary"]["pairs"]
    assert t2["Test mode"].tolist() == [p["test_mode"] for p in pairs]
    assert t2["FE mode"].tolist() == [p["fe_mode"] for p in pairs]
    assert t2["MAC (real shapes)"].to_numpy() == pytest.approx([p["mac"] for p in pairs], abs=0)
    # the reduced set keeps paired modes within 5 % (the paper's rule, select defaults)
    for m in j["stages"]["select"]["summary"]["selected"]:
        assert abs(m["fe_hz"] - m["test_hz"]) / m["test_hz"] <= 0.05 + 1e-12
    sim = j["stages"]["simulate"]["summary"]
    assert sim["speeds_rpm"] == [1500.0, 2000.0]
    assert sim["mesh_frequency_hz"] == pytest.approx([700.0, 2000.0 * 28 / 60])
    assert set(sim["mesh_amplitude"]) == set(sim["sensors"])


def test_fe_solved_once(clean_run):
    """One FE solve per study: the only stage that runs the eigen-solution is 'fe'."""
    _study, out, _j = clean_run
    log = [r for r in stage_log(out) if r["action"] == "ran"]
    assert [r["stage"] for r in log] == STAGES
    assert len(list((out / "cache").glob("fe-*"))) == 1


@pytest.fixture()
def copy_of(clean_run, tmp_path):
    """A copy of the clean run's study folder (study file, rig, out dir with its cache)."""
    study, _out, _ = clean_run
    dst = tmp_path / "copy"
    shutil.copytree(study.parent, dst)
    return dst / "study.toml", dst / "out"


def test_second_run_does_no_stage_work(copy_of):
    study, out = copy_of
    before = {p.name: p.stat().st_mtime_ns for p in (out / "cache").glob("*/manifest.json")}
    j = json.loads(run_cli("study", study, "--out", out, "--json").stdout)
    assert all(s["cached"] for s in j["stages"].values())
    assert last_run(out) == dict.fromkeys(STAGES, "cached")
    run = stage_log(out)[-1]["run"]
    assert not [r for r in stage_log(out) if r["run"] == run and r["action"] == "start"]
    assert {p.name: p.stat().st_mtime_ns for p in (out / "cache").glob("*/manifest.json")} == before
    assert (out / "report.html").is_file()


def test_changed_simulate_key_reruns_exactly_simulate_and_report(copy_of):
    study, out = copy_of
    text = study.read_text()
    assert text.count("revolutions = 2") == 1
    study.write_text(text.replace("revolutions = 2", "revolutions = 3"))
    j = json.loads(run_cli("study", study, "--out", out, "--json").stdout)
    expect = dict.fromkeys(STAGES[:5], "cached") | {"simulate": "ran", "report": "ran"}
    assert last_run(out) == expect
    assert {k: ("cached" if v["cached"] else "ran") for k, v in j["stages"].items()} == expect


def test_changed_report_title_reruns_only_the_report(copy_of):
    study, out = copy_of
    study.write_text(study.read_text().replace('title = "Small test study"', 'title = "Renamed"'))
    run_cli("study", study, "--out", out)
    assert last_run(out) == dict.fromkeys(STAGES[:6], "cached") | {"report": "ran"}
    assert "<title>Renamed</title>" in (out / "report.html").read_text()


def test_until_stops_and_removes_later_exports(copy_of):
    study, out = copy_of
    j = json.loads(run_cli("study", study, "--out", out, "--until", "fit", "--json").stdout)
    assert list(j["stages"]) == ["frf", "fit"] and j["report"] is None and j["table2_csv"] is None
    assert (out / "test_modes.uff").is_file()
    for name in ("report.html", "table2.csv", "reduced_modes.uff"):
        assert not (out / name).exists(), name  # DIR never mixes two states of the study


def test_force_reruns(copy_of):
    study, out = copy_of
    j = json.loads(run_cli("study", study, "--out", out, "--until", "fe", "--force", "--json").stdout)
    assert not any(s["cached"] for s in j["stages"].values())
    assert last_run(out) == {"frf": "ran", "fit": "ran", "fe": "ran"}
    assert len(list((out / "cache").glob("fe-*"))) == 1  # replaced, not duplicated


def test_stdout_is_only_json_and_quiet(copy_of):
    study, out = copy_of
    r = run_cli("study", study, "--out", out, "--json")
    assert json.loads(r.stdout)["report"] == str(out / "report.html")  # one object, nothing else
    assert r.stdout.count("\n") == 1
    assert f"emacorr: wrote {out / 'report.html'}" in r.stderr  # the CLI-wide written-file list
    r = run_cli("--quiet", "study", study, "--out", out, "--json")
    assert r.stderr == "" and json.loads(r.stdout)["written"]


def test_amplitudes_in_cache_are_the_json(clean_run):
    _study, out, j = clean_run
    from emacorr.study.store import load_arrays

    a = load_arrays(next((out / "cache").glob("simulate-*")) / "simulation.npz")
    sim = j["stages"]["simulate"]["summary"]
    for i, s in enumerate(a["sensors"].tolist()):
        assert np.array_equal(a["mesh_amplitude"][:, i], sim["mesh_amplitude"][s])


def test_progress_bars_on_a_terminal_only(copy_of):
    """With stderr a terminal (a pty), tqdm bars for the stages and the pLSCF orders appear on it;
    stdout still carries only the JSON.  Without a terminal (every other test) stderr has none."""
    import fcntl
    import os
    import pty
    import struct
    import subprocess
    import sys
    import termios

    study, out = copy_of
    master, slave = pty.openpty()
    fcntl.ioctl(slave, termios.TIOCSWINSZ, struct.pack("HHHH", 40, 160, 0, 0))  # a terminal has a size
    env = dict(os.environ, MPLBACKEND="Agg")
    p = subprocess.Popen([sys.executable, "-m", "emacorr", "study", str(study), "--out", str(out), "--until", "fit",
                          "--force", "--json"], stdout=subprocess.PIPE, stderr=slave, env=env)
    os.close(slave)
    chunks = []
    while True:
        try:
            b = os.read(master, 65536)
        except OSError:  # EIO: the child closed the terminal
            break
        if not b:
            break
        chunks.append(b)
    stdout = p.communicate(timeout=600)[0]
    os.close(master)
    assert p.returncode == 0
    tty = b"".join(chunks).decode("utf-8", "replace")
    assert "study: fit" in tty and "pLSCF orders" in tty
    assert json.loads(stdout)["stages"]["fit"]["cached"] is False
    r = run_cli("study", study, "--out", out, "--until", "fit")
    assert "pLSCF" not in r.stderr and "\r" not in r.stderr
