"""The demo is the study: `make demo` and measurements/demo.sh run `emacorr study` on the
bundled study file, and that file is valid as it is committed.

Oracles: the Makefile and demo.sh texts (what they run), and the study validator itself
(:func:`emacorr.study.load_study` reads every input the demo names).
"""

from __future__ import annotations

import re
import subprocess
from pathlib import Path

from emacorr.study import load_study, plan

ROOT = Path(__file__).resolve().parents[2]
DEMO = ROOT / "measurements" / "demo.sh"
STUDY = ROOT / "measurements" / "nasa_rig_study.toml"


def test_bash_syntax():
    assert subprocess.run(["bash", "-n", str(DEMO)]).returncode == 0


def test_make_demo_runs_the_bundled_study():
    mk = (ROOT / "Makefile").read_text()
    recipe = re.search(r"^demo:.*\n((?:\t.*\n)+)", mk, re.M).group(1)
    assert "-m emacorr study measurements/nasa_rig_study.toml --out $(DEMO_OUT)" in recipe
    assert "emacorr study \"$here/nasa_rig_study.toml\"" in DEMO.read_text()


def test_bundled_study_file_is_valid_and_runs_every_stage():
    study = load_study(STUDY)  # reads the FRF file to check the band, loads the rig and housing
    assert [s.name for s in plan(study)] == ["frf", "fit", "fe", "correlate", "select", "simulate", "operating",
                                           "report"]
    rpm = study.options["simulate"]["speeds_rpm"]
    # the paper's two resonances are in the sweep (FACTS.md: mesh near 658 Hz and 2536 Hz)
    assert 1500.0 in rpm and 5500.0 in rpm and max(rpm) == 6000.0
    assert study.options["fit"]["band_hz"] == (400.0, 3000.0)
