"""Bad input to ``emacorr frf`` / ``emacorr fit`` found in the issue #3 audit.

Oracle: issue #3 "Bad input ... each gets a clear error or warning naming the cause, never a
silent wrong answer" and issue #2 item 6 (one line ``emacorr: error: ...``, exit 2, a failed
command leaves no output file).  Before the fixes: ``--f-max-hz -5`` printed an empty FRFSet and
exited 0 with numpy "Mean of empty slice" warnings; ``--df-hz 1e6`` said "n_fft ... found 0"
without naming --df-hz; an unknown channel did not name the option nor the file; a bad
``--plot`` folder failed after ``--out`` was already written; the --modes warning printed
``np.str_('o')``.
"""

from __future__ import annotations

import warnings
from pathlib import Path

import pytest

from emacorr.cli import main

DATA = Path(__file__).resolve().parents[1] / "data" / "mssp-image-tutorial" / "view_0.hdf5"
FRF_ARGS = ["frf", str(DATA), "--input", "force", "--output", "acc"]


def _run(capsys, argv):
    rc = main(argv)
    out = capsys.readouterr()
    return rc, out.out, out.err


def _one_error_line(err):
    lines = err.splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("emacorr: error: ")
    return lines[0]


@pytest.mark.parametrize(
    "extra, cause",
    [
        (["--f-max-hz", "-5"], "--f-max-hz: expected > 0 Hz, found -5.0"),
        # view_0.hdf5: 25 600 Hz sampling, default segment 8192 samples -> 3.125 Hz lines
        (["--f-max-hz", "0.1"], "--f-max-hz: 0.1 Hz keeps no line; the first line above 0 Hz is at 3.125 Hz"),
        (["--df-hz", "1e6"], "--df-hz: 1e+06 Hz gives segments of 0 samples at 25600 Hz sampling; "
                             "expected --df-hz <= 3200 Hz"),
    ],
)
def test_frf_axis_options_refused_with_their_name(tmp_path, capsys, extra, cause):
    out_file = tmp_path / "h.uff"
    rc, out, err = _run(capsys, FRF_ARGS + extra + ["--out", str(out_file)])
    assert rc == 2 and out == ""
    assert cause in _one_error_line(err)
    assert not out_file.exists() and list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("option", ["--input", "--output"])
def test_frf_unknown_channel_names_option_and_file(capsys, option):
    argv = ["frf", str(DATA), "--input", "force", "--output", "acc"]
    argv[argv.index(option) + 1] = "nope"
    rc, out, err = _run(capsys, argv)
    line = _one_error_line(err)
    assert rc == 2 and out == ""
    assert f"{option} of view_0.hdf5: channel 'nope': not found" in line
    assert "['force', 'acc', 'trigger']" in line


@pytest.fixture(scope="module")
def plate_uff(tmp_path_factory):
    p = tmp_path_factory.mktemp("plate") / "plate.uff"
    assert main(FRF_ARGS + ["--df-hz", "2", "--f-max-hz", "1000", "--response-dofs", "2:+Z",
                            "--reference-dofs", "1:+Z", "--out", str(p)]) == 0
    return p


def test_fit_bad_plot_folder_leaves_no_out_file(tmp_path, capsys, plate_uff):
    blocker = tmp_path / "file"
    blocker.write_text("a file, not a folder")
    out_file = tmp_path / "modes.uff"
    rc, out, err = _run(capsys, ["fit", str(plate_uff), "--band", "80", "500", "--out", str(out_file),
                                 "--plot", str(blocker / "plots")])
    assert rc == 2 and out == ""
    assert f"--plot {blocker / 'plots'}: cannot create the folder" in _one_error_line(err)
    assert not out_file.exists()


def test_failed_fit_leaves_no_plot_folder(tmp_path, capsys, plate_uff):
    plots = tmp_path / "plots"
    rc, _out, err = _run(capsys, ["fit", str(plate_uff), "--band", "5000", "6000", "--plot", str(plots)])
    assert rc == 2 and "outside the data" in _one_error_line(err)
    assert not plots.exists()


def test_manual_pick_warning_prints_the_status_plainly(plate_uff):
    """The 130 Hz pick is unstable at max order 40 (plate modes at 126 / 214 Hz): warned as 'o'/'f'..."""
    import emacorr
    from emacorr.ema import fit

    frf = emacorr.read(plate_uff).frf
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        fit(frf, band_hz=(80, 500), max_order=40, modes_hz=[130.0])
    msgs = [str(w.message) for w in caught if "--modes 130 Hz" in str(w.message)]
    assert len(msgs) == 1
    assert "np.str_" not in msgs[0] and "with status '" in msgs[0]
