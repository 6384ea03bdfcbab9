"""Issue #10, outside review of the automatic fit: the documented plate fit, order-plan wording,
the empty-band warning.

Truth: the five published plate modes near 126, 214, 264, 348, 451 Hz (docs/ema.md, the
mssp-image-tutorial data of tests/data); the as-built modes of the virtual housing test
(measurements/data/housing_test_info.json).
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from emacorr.cli import main

ROOT = Path(__file__).resolve().parents[2]
DATA = ROOT / "tests" / "data" / "mssp-image-tutorial" / "view_0.hdf5"
PLATE_HZ = [126, 214, 264, 348, 451]


@pytest.fixture(scope="module")
def plate_uff(tmp_path_factory):
    p = tmp_path_factory.mktemp("plate") / "plate.uff"
    assert main(["frf", str(DATA), "--input", "force", "--output", "acc", "--df-hz", "2", "--f-max-hz", "1000",
                 "--response-dofs", "2:+Z", "--reference-dofs", "1:+Z", "--out", str(p), "--quiet"]) == 0
    return p


def _fit_json(capsys, argv):
    capsys.readouterr()
    assert main(["fit", *argv, "--json"]) == 0
    out = capsys.readouterr()
    return json.loads(out.out), out.err


def test_plate_documented_band_gives_the_five_modes(plate_uff, capsys):
    """docs/ema.md: 80-500 Hz with default options gives the five published modes and nothing
    else (review: 10 modes at order 141, computational columns of the single FRF kept)."""
    d, _err = _fit_json(capsys, [str(plate_uff), "--band", "80", "500"])
    f = np.array([m["frequency_hz"] for m in d["modes"]])
    assert len(f) == 5, np.round(f, 1)
    assert np.all(np.abs(f - PLATE_HZ) <= 0.01 * np.array(PLATE_HZ)), np.round(f, 1)
    assert d["reconstruction_error"] <= 0.15
    # the columns of computational poles the single FRF shows are listed, each with its reason
    inside = [r for r in d["rejected_columns"] if 80 <= r["frequency_hz"] <= 500]
    assert inside and all(r["reason"] and r["detail"] for r in inside)


def test_plate_narrow_band_no_curve_fit_pole(plate_uff, capsys):
    """200-400 Hz: exactly the published modes inside (214, 264, 348 Hz); the 286 Hz column that
    the rest of the model absorbs when removed is not a mode (main before: 214, 264, 286, 348)."""
    d, _err = _fit_json(capsys, [str(plate_uff), "--band", "200", "400"])
    f = np.array([m["frequency_hz"] for m in d["modes"]])
    want = np.array([214, 264, 348])
    assert len(f) == 3 and np.all(np.abs(f - want) <= 0.01 * want), np.round(f, 1)


def test_plan_does_not_quote_a_rank_of_a_single_frf(plate_uff, capsys):
    """One FRF has rank 1 whatever it holds: the plan must not print 'FRF matrix rank 0'."""
    d, _err = _fit_json(capsys, [str(plate_uff), "--band", "80", "500"])
    assert "rank 0" not in d["order_range"]["reason"]
    assert "rank not used" in d["order_range"]["reason"]


def test_empty_band_warning_names_the_rejected_columns_and_the_clipped_band():
    """Housing test, --band 3100 3300: the data end at 3200 Hz (housing_test_info.json
    frequency_axis_hz) and the as-built 3103.73 Hz mode sits 3 % below that edge.  When no mode
    passes, the warning quotes the band fitted (3100..3200) and names the stable columns rejected
    in it, not a bare 'no mode'."""
    import warnings

    import emacorr.io
    from emacorr.ema import fit

    frf = emacorr.io.read(ROOT / "measurements" / "data" / "housing_test_frf.uff").frf
    with warnings.catch_warnings(record=True) as w:
        warnings.simplefilter("always")
        r = fit(frf, band_hz=(3100.0, 3300.0))
    msgs = [str(x.message) for x in w if "no mode" in str(x.message)]
    if len(r.modes):  # the 3103.73 Hz mode found: then nothing to warn about
        assert abs(r.modes.frequency_hz[0] - 3103.73) <= 1e-3 * 3103.73
        assert not msgs
        return
    assert len(msgs) == 1, [str(x.message) for x in w]
    assert "3100..3200 Hz" in msgs[0] and "3300" not in msgs[0]
    band_rej = [x for x in r.rejected if 3100 <= x.frequency_hz <= 3200 and x.reason != "out_of_band"]
    assert band_rej, "a stable column of the 3103.73 Hz mode exists in the band"
    assert f"{band_rej[0].frequency_hz:.1f} Hz" in msgs[0] or any(f"{x.frequency_hz:.1f} Hz" in msgs[0] for x in band_rej)


def test_stabilization_chart_stays_readable_with_many_rejected_columns(mck):
    """Review: with many rejected columns the per-column reason labels along the top overlapped
    into illegible text and the legend covered the left guard zone.  Now: no two text labels of
    the chart overlap, each reason is one legend entry with its count, and the legend lies
    outside the plotting area (so it covers no guard zone and no pole)."""
    from emacorr.ema import fit
    from emacorr.ema.selection import RejectedColumn
    from emacorr.report.ema_plots import plot_stabilization

    frf = mck["frf"].select(responses=mck["frf"].responses[:20]).band(90, 500)
    r = fit(frf, band_hz=(90, 500), max_order=20)
    reasons = ["short", "intermittent", "mpc", "shadow"]
    rej = [RejectedColumn(150.0 + 2.0 * k, 0.01, 6, 8, 0.9, reasons[k % 4], "test") for k in range(40)]
    ax = plot_stabilization(r.stabilization, frequency_hz=r.band_frf.frequency_hz, curve=r.cmif[0],
                            selected_hz=r.modes.frequency_hz, rejected=rej, band_hz=(100, 480))
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    fig = ax.figure
    FigureCanvasAgg(fig).draw()
    rend = fig.canvas.get_renderer()
    boxes = [t.get_window_extent(rend) for t in ax.texts if t.get_text()]
    for i in range(len(boxes)):
        for j in range(i + 1, len(boxes)):
            assert not boxes[i].overlaps(boxes[j]), (ax.texts[i].get_text(), ax.texts[j].get_text())
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    for reason in reasons:
        assert f"rejected: {reason} (10)" in labels, labels
    assert len([ln for ln in ax.lines if ln.get_linestyle() == "--"]) == 40  # one line per column
    leg = ax.get_legend().get_window_extent(rend)
    assert not leg.overlaps(ax.get_window_extent(rend))


# --- outside review 4 (after the pole refinement) ---------------------------------------------------


def test_no_reported_mode_fails_the_mpc_test_heavy_damping():
    """5 % damped modes, 9 responses, 1 reference, 1 % noise (review: a 6th mode at 174 Hz was
    reported with MPC 0.23, the MPC test not being repeated after the last LSFD).  Every reported
    mode passes the documented MPC >= 0.6 and the true modes are found (exact modes of the
    synthetic system, emacorr.ema.synthetic)."""
    import warnings

    from emacorr.ema import fit
    from emacorr.ema.synthetic import add_complex_noise, mck_frf, mck_modes, mck_system

    system = mck_system([100, 160, 230, 310, 420], n_dof=9, damping_ratio=0.05, seed=5)
    truth = mck_modes(system).band(0.0, 600.0)
    ref = int(np.argmax(np.abs(np.asarray(truth.shapes)).min(axis=1)))
    frf = add_complex_noise(mck_frf(system, np.arange(0.0, 600.25, 0.5), [ref], kind="accelerance"), 0.01, seed=2)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        r = fit(frf, band_hz=(50.0, 500.0))
    assert np.all(r.mpc >= 0.6), (np.round(r.modes.frequency_hz, 2), np.round(r.mpc, 3))
    inside = truth.frequency_hz[(truth.frequency_hz > 60) & (truth.frequency_hz < 480)]
    assert len(r.modes) == len(inside), np.round(r.modes.frequency_hz, 2)
    np.testing.assert_allclose(np.sort(r.modes.frequency_hz), np.sort(inside), rtol=2e-3)


def test_a_band_whose_neighbour_the_model_lacks_is_said_and_not_refined(plate_uff, capsys):
    """200-320 Hz on the plate: the 348 Hz mode in the guard zone is rejected, the model reproduces the
    band poorly.  The fit says so (reconstruction warning), skips the refinement (which would bend
    the 264 Hz pole towards the missing mode: 0.36 % in the review) and 264 Hz agrees with the wide
    band within 0.1 %."""
    wide, _ = _fit_json(capsys, [str(plate_uff), "--band", "80", "500"])
    d, _ = _fit_json(capsys, [str(plate_uff), "--band", "200", "320"])
    f_w = min((m["frequency_hz"] for m in wide["modes"]), key=lambda x: abs(x - 264))
    f_n = min((m["frequency_hz"] for m in d["modes"]), key=lambda x: abs(x - 264))
    assert abs(f_n - f_w) <= 1e-3 * f_w, (f_n, f_w)
    if d["reconstruction_error"] > 0.3:
        assert any("reconstruction error" in w for w in d["warnings"]), d["warnings"]
    if d["refinement"]["misfit_before"] > 0.15:
        assert d["refinement"]["accepted"] is False and "skipped" in d["refinement"]["note"]


def test_order_advice_stays_within_the_lines(plate_uff, capsys):
    """--max-order 300 on 80-500 Hz (376 lines in the fitted band): the advice may not name an order
    the lines cannot carry (review: 'try --max-order 480'), and names the option once."""
    d, _ = _fit_json(capsys, [str(plate_uff), "--band", "80", "500", "--max-order", "300"])
    for w in d["warnings"]:
        if "top model order" in w:
            assert w.count("--max-order") <= 1, w
            if "try --max-order" in w:
                n = int(w.split("try --max-order ")[1].split()[0])
                assert n < 376, w


def test_plain_text_frf_can_be_fitted_and_unresolved_damping_is_said(capsys):
    """fit takes --df-hz and --kind for a one-complex-per-line file (review: it could not); the
    pyuff showcase FRF has modes with 0.01-0.06 % damping at 1 Hz lines, whose half-power bandwidth
    (0.1-0.6 Hz) the lines cannot resolve: one warning says so."""
    text = ROOT / "tests" / "data" / "pyuff" / "meas_point_1.txt"
    d, _ = _fit_json(capsys, [str(text), "--band", "10", "900", "--df-hz", "1", "--kind", "accelerance"])
    assert d["modes"]
    assert any("narrower than the line spacing 1 Hz" in w for w in d["warnings"]), d["warnings"]


def test_a_band_with_too_few_lines_is_refused_naming_the_count():
    """Review: a one-line file gave '--band: expected f_hi_hz > f_lo_hz, found 302..302' and three
    lines 'over 0 model orders'; a band of fewer than 8 lines is refused with the count."""
    from emacorr import Dofs, FRFSet
    from emacorr.ema import fit
    from emacorr.errors import ParameterError

    f = np.array([302.0, 304.0, 306.0])
    frf = FRFSet(f, np.ones((1, 1, 3), complex), Dofs.from_labels(["1:+Z"]), Dofs.from_labels(["1:+Z"]),
                 kind="accelerance", name="three.csv")
    with pytest.raises(ParameterError, match=r"three\.csv holds 3 line\(s\) there .* at least 8"):
        fit(frf, band_hz=(0.0, 1000.0))
