"""The optional [update] stage: between correlate and select, the reduced set comes from the
updated model (issue #12).  The small study of tests/study/_util.py (fit 300-1700 Hz, 20 mm FE
mesh; its session run reused through the cache) with top and side thickness updated, run up to
select through the real CLI.

Oracle for "from the updated model": select's kept FE modes are exactly the updated model's
pairs within select.freq_tol_pct (the update stage's correlation in fe.band_hz), and the
exported updated_housing.toml holds the update's estimates.
"""

from __future__ import annotations

import json
import shutil

import pytest

from emacorr.fe import load_config
from emacorr.study.config import load_study
from emacorr.study.schema import StudyError

from ._util import STUDY_TEXT, last_run, run_cli, write_study

UPDATE = '\n[update]\nparameters = ["thickness.top_m", "thickness.side_m:0.008:0.011"]\nmax_iterations = 8\n'


@pytest.fixture(scope="module")
def updated_run(clean_run, tmp_path_factory):
    """The session's clean run of the small study, copied, with [update] added: run to select."""
    study, _, _ = clean_run
    dst = tmp_path_factory.mktemp("study_update") / "copy"
    shutil.copytree(study.parent, dst)
    (dst / "study.toml").write_text((dst / "study.toml").read_text() + UPDATE)
    out = dst / "out"
    r = run_cli("study", dst / "study.toml", "--out", out, "--until", "select", "--json", "--quiet")
    return out, json.loads(r.stdout)


def test_update_runs_between_correlate_and_select(updated_run):
    out, obj = updated_run
    assert list(obj["stages"]) == ["frf", "fit", "fe", "correlate", "update", "select"]
    # adding [update] reruns exactly update and select (select's key now includes update's)
    assert last_run(out) == {"frf": "cached", "fit": "cached", "fe": "cached", "correlate": "cached",
                             "update": "ran", "select": "ran"}
    u = obj["stages"]["update"]["summary"]
    assert [p["key"] for p in u["parameters"]] == ["thickness.top_m", "thickness.side_m"]
    before = max(abs(p["diff_pct"]) for p in u["pairs_before"])
    after = max(abs(p["diff_pct"]) for p in u["pairs_after"])
    assert after < before
    cfg = load_config(out / "updated_housing.toml")
    assert cfg.t_top_m == pytest.approx(u["parameters"][0]["after"], rel=1e-12)
    assert cfg.t_side_m == pytest.approx(u["parameters"][1]["after"], rel=1e-12)
    assert cfg.element_size_m == 0.02  # the study's fe.element_size_m: the mesh the estimates belong to


def test_select_takes_the_updated_model(updated_run):
    _, obj = updated_run
    u = obj["stages"]["update"]["summary"]
    s = obj["stages"]["select"]["summary"]
    kept = {(m["test_mode"], m["fe_mode"]) for m in s["selected"] if m["test_mode"] is not None}
    expect = {(p["test_mode"], p["fe_mode"]) for p in u["pairs_updated_band"]
              if abs(p["diff_pct"]) <= s["freq_tol_pct"] and p["mac"] >= s["min_mac"]}
    assert kept == expect
    fe_hz = {p["fe_mode"]: p["fe_hz"] for p in u["pairs_updated_band"]}
    assert all(m["fe_hz"] == pytest.approx(fe_hz[m["fe_mode"]], rel=1e-12) for m in s["selected"] if m["test_mode"])


def test_update_section_errors(tmp_path):
    p = write_study(tmp_path / "a", STUDY_TEXT + "\n[update]\nmax_iterations = 3\n")
    with pytest.raises(StudyError, match=r"update\.parameters: required when the \[update\] section is given"):
        load_study(p)
    p = write_study(tmp_path / "b", STUDY_TEXT + '\n[update]\nparameters = ["box.height_z_m"]\n')
    with pytest.raises(StudyError, match=r"update\.parameters: parameter 'box\.height_z_m'.*changes the mesh"):
        load_study(p)
