"""Inputs checked for the job before any work; every refusal in the words of the command line.

Oracle: issue #17 item 3 ("a geometry file must hold the nodes the FRFs name (say how many are
missing), an export's extension must fit its option, every refusal names the CLI option, not a
Python keyword") and the bundled files' own counts: the housing FRFs name 116 nodes and the
LMS Test.Lab export holds 36 nodes numbered 1-36 (README, ``emacorr inspect``); view_0.hdf5 is
time data sampled at 25600 samples/s (Nyquist 12800 Hz).
"""

from __future__ import annotations

from pathlib import Path

import pytest

from emacorr.cli import build_parser, main
from emacorr.cli._common import cli_wording

ROOT = Path(__file__).resolve().parents[2]
MEAS = ROOT / "measurements" / "data"
FRF = str(MEAS / "housing_test_frf.uff")
GEOM = str(MEAS / "housing_test_geometry.uff")
TESTLAB = str(MEAS / "TestLab 161 164 18 15 82.uff")
TIME = str(MEAS / "view_0.hdf5")
TEXT = str(ROOT / "tests" / "data" / "pyuff" / "meas_point_1.txt")


def _run(capsys, *argv):
    rc = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return rc, out, err


@pytest.mark.parametrize("where", ["before", "after"])
def test_fit_geometry_without_geometry_is_refused_naming_the_option(capsys, tmp_path, where):
    opt = ["--geometry", TIME]
    argv = [*opt, FRF, "--band", 400, 600] if where == "before" else [FRF, "--band", 400, 600, *opt]
    rc, out, err = _run(capsys, "fit", *argv, "--out", tmp_path / "m.uff")
    assert rc == 2 and out == ""
    assert f"emacorr: error: --geometry {TIME}: holds no geometry" in err
    assert "found time data (3 channels)" in err
    assert not (tmp_path / "m.uff").exists()


@pytest.mark.parametrize("where", ["before", "after"])
def test_fit_geometry_missing_nodes_refused_with_the_count(capsys, where):
    opt = ["--geometry", TESTLAB]
    argv = [*opt, FRF, "--band", 400, 600] if where == "before" else [FRF, "--band", 400, 600, *opt]
    rc, _, err = _run(capsys, "fit", *argv)
    assert rc == 2
    # 116 nodes named by the FRFs, 36 (ids 1-36) in the Test.Lab file: 80 missing, the first is 37
    assert "--geometry" in err and "80 of the 116 nodes the FRFs name are missing" in err
    assert "the geometry has 36 nodes; missing: 37, 38" in err


def test_correlate_test_geometry_missing_nodes_refused(capsys, tmp_path):
    rc, _, err = _run(capsys, "fit", FRF, "--band", 600, 700, "--max-order", 20, "--out", tmp_path / "m.uff")
    assert rc == 0, err
    rc, _, err = _run(capsys, "correlate", "--test", tmp_path / "m.uff", "--fe", tmp_path / "m.uff",
                      "--test-geometry", TESTLAB)
    assert rc == 2 and "--test-geometry" in err and "80 of the 116 nodes the test modes name are missing" in err
    rc, _, err = _run(capsys, "correlate", "--test", tmp_path / "m.uff", "--fe", tmp_path / "m.uff",
                      "--fe-geometry", TIME)
    assert rc == 2 and f"--fe-geometry {TIME}: holds no geometry" in err


@pytest.mark.parametrize("argv, option", [
    (["fit", FRF, "--band", 400, 600, "--out", "{tmp}/modes.vtu"], "--out"),
    (["frf", TIME, "--input", "force", "--output", "acc", "--out", "{tmp}/frf.vtu"], "--out"),
    (["convert", "--df-hz", 1, TEXT, "{tmp}/x.vtu"], "OUT"),
])
def test_output_extension_refused_before_work(capsys, tmp_path, argv, option):
    argv = [str(a).replace("{tmp}", str(tmp_path)) for a in argv]
    rc, _, err = _run(capsys, *argv)
    assert rc == 2 and f"emacorr: error: {option} " in err and "found '.vtu'" in err
    assert list(tmp_path.iterdir()) == []


def test_convert_messages_name_cli_options(capsys, tmp_path):
    rc, _, err = _run(capsys, "convert", "--df-hz", 1, TEXT, tmp_path / "x.vtu")
    assert rc == 2 and "--format" in err and "format=" not in err
    rc, _, err = _run(capsys, "convert", "--df-hz", 1, TEXT, tmp_path)
    assert rc == 2 and "is a folder; expected a file name" in err
    rc, _, err = _run(capsys, "convert", "--df-hz", 1, TEXT, "--format", "uff", tmp_path / "x.dat")
    assert rc == 0 and (tmp_path / "x.dat").exists()


@pytest.mark.parametrize("command", ["inspect", "convert"])
def test_text_file_without_df_hz_names_the_option(capsys, tmp_path, command):
    extra = [tmp_path / "x.uff"] if command == "convert" else []
    rc, _, err = _run(capsys, command, TEXT, *extra)
    assert rc == 2
    assert "has no frequency axis; give its line spacing with --df-hz" in err
    assert "df_hz=" not in err and "frequency_hz=" not in err


def test_text_with_several_numbers_per_line_is_not_a_complex_column(capsys, tmp_path):
    """A table of numbers (e.g. an frd-like or Nastran punch block) is not read as one complex per line."""
    p = tmp_path / "table.dat"
    p.write_text("    1  2.0E+00  3.0E+00\n    2  2.0E+00  3.0E+00\n")
    rc, _, err = _run(capsys, "inspect", "--df-hz", 1, p)
    assert rc == 2 and "expected a complex number" not in err
    assert "a CalculiX .frd (first line '    1C')" in err


def test_frf_f_max_above_nyquist_says_the_cap_in_one_line(capsys, tmp_path):
    rc, _, err = _run(capsys, "frf", TIME, "--input", "force", "--output", "acc", "--f-max-hz", 50000,
                      "--out", tmp_path / "f.uff")
    assert rc == 0
    warnings = [ln for ln in err.splitlines() if ln.startswith("emacorr: warning:")]
    assert warnings == [f"emacorr: warning: --f-max-hz 50000: above the Nyquist frequency of {TIME} "
                        f"(25600 samples/s); the FRFs end at 12800 Hz"]


def test_library_keywords_become_cli_options(capsys):
    rc, _, err = _run(capsys, "frf", TIME, "--input", "force", "--output", "acc", "--n-fft", 4)
    assert rc == 2 and "emacorr: error: --n-fft: expected 8..51200 samples" in err
    rc, _, err = _run(capsys, "frf", TIME, "--input", "force", "--output", "trigger")
    assert "(pass --kind to say otherwise)" in err and "kind=" not in err


def test_cli_wording_maps_dest_to_option_only():
    fe = build_parser()._subparsers._group_actions[0].choices["frf"]
    assert cli_wording("n_fft: expected 8; pass df_hz= or kind=", fe) == "--n-fft: expected 8; pass --df-hz or --kind"
    # a keyword that is no option of the command, or part of a longer name, stays as it is
    assert cli_wording("pass frequency_hz= or at_zero_hz=", fe) == "pass frequency_hz= or at_zero_hz="


def test_more_refusals_name_the_option(capsys):
    rc, _, err = _run(capsys, "fe", "housing", "--element-size", 0)
    assert rc == 2 and "emacorr: error: --element-size: expected a mesh size > 0 m, found 0" in err
    rc, _, err = _run(capsys, "frf", TIME, "--input", "force", "--output", "acc", "--response-dofs", "1:Q")
    assert rc == 2 and "emacorr: error: --response-dofs: DOF label '1:Q'" in err


def test_fit_band_beyond_the_data_says_the_cap(capsys):
    # the housing FRFs hold 0-3200 Hz (README: inspect --json)
    _rc, _, err = _run(capsys, "fit", FRF, "--band", 3000, 5000, "--max-order", 10)  # the fit itself may find nothing
    warn = [ln for ln in err.splitlines() if ln.startswith("emacorr: warning: --band")]
    assert warn == [f"emacorr: warning: --band 3000 5000: the FRFs of {FRF} hold 0-3200 Hz; fitting 3000-3200 Hz"]


def test_text_file_kind_is_asked_for_or_warned(capsys):
    """A plain one-complex-per-line file cannot say what its values are (tests/data/PROVENANCE.md:
    meas_point_1.txt holds accelerances, which nothing in the file tells): without --kind the
    values are taken as accelerance with a warning naming the option; with --kind they are what it
    says and nothing is warned."""
    import json

    rc, out, err = _run(capsys, "inspect", "--df-hz", 1, TEXT, "--json")
    assert rc == 0 and json.loads(out)["frf"]["kind"] == "accelerance"
    assert "taking them as accelerance" in err and "--kind" in err
    rc, out, err = _run(capsys, "inspect", "--df-hz", 1, "--kind", "mobility", TEXT, "--json")
    assert rc == 0 and json.loads(out)["frf"]["kind"] == "mobility"
    assert "accelerance" not in err
