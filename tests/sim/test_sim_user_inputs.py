"""Inputs an outside review tried (2026-12-22): a low-speed run with the automatic casing band, a run-in
too short for a periodic response, and housing sizes that cannot be meshed (unit slips)."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from simrigs import two_shaft

from emacorr.errors import EmacorrWarning, ParameterError
from emacorr.fe import build_housing, load_config
from emacorr.fe.config import Sensor
from emacorr.sim.config import BAND_MARGIN, casing_band_hz, load_rig
from emacorr.sim.model import assemble, reduce
from emacorr.sim.simulate import RunOptions
from emacorr.sim.sweep import sweep


def test_auto_casing_band_keeps_the_papers_3_khz_at_low_speed_and_follows_the_top_speed():
    spec = load_rig()  # the bundled NASA rig: f_hi_hz = "auto", 28 teeth, 2 harmonics, margin 1.5
    margin = spec.raw["casing"]["band_margin"]
    assert margin == BAND_MARGIN
    # 500 rpm alone: 1.5 x 2 x 28 x 500/60 = 700 Hz holds only the first housing mode (674 Hz)
    assert casing_band_hz(spec, [500.0]) == pytest.approx(3000.0)
    # 6000 rpm: the 2nd mesh harmonic (5.6 kHz) with the margin
    assert casing_band_hz(spec, [500.0, 6000.0]) == pytest.approx(margin * 2 * 28 * 6000 / 60)


def test_a_run_in_too_short_to_settle_is_said_in_one_warning_naming_the_speeds():
    ms = reduce(assemble(two_shaft(n_nodes=5)), 8000.0)
    opts = RunOptions(record_revolutions=1, max_runin_revolutions=1, periodic_tolerance=1e-12)
    with warnings.catch_warnings(record=True) as w:
        warnings.simplefilter("always")
        res = sweep(ms, [900.0, 1200.0], opts, workers=1)
    assert not any(g.periodic.any() for g in res.groups)
    msg = [str(x.message) for x in w if issubclass(x.category, EmacorrWarning) and "did not settle" in str(x.message)]
    assert len(msg) == 1
    assert "900, 1200 rpm" in msg[0] and "max_runin_revolutions" in msg[0] and "2 of 2 speeds" in msg[0]


def test_settled_runs_give_no_such_warning():
    ms = reduce(assemble(two_shaft(n_nodes=5)), 8000.0)
    with warnings.catch_warnings(record=True) as w:
        warnings.simplefilter("always")
        res = sweep(ms, [900.0], RunOptions(record_revolutions=1, max_runin_revolutions=10, periodic_tolerance=0.05),
                    workers=1)
    assert res.groups[0].periodic.all()
    assert not [x for x in w if "did not settle" in str(x.message)]


def test_a_housing_in_millimetres_is_refused_before_meshing():
    with pytest.raises(ParameterError, match=r"element_size_m.*nodes.*Lengths are in metres"):
        load_config(length_x_m=250.0)  # 250 mm typed as 250 m: 1.7 million nodes
    with pytest.raises(ParameterError, match=r"element_size_m.*at most 200,000 nodes"):
        load_config(element_size_m=0.001)
    with pytest.raises(ParameterError, match=r"element_size_m\): expected at most half the smallest box dimension"):
        load_config(element_size_m=20.0)


def test_a_sensor_off_the_housing_is_refused_not_snapped():
    cfg = load_config(element_size_m=0.03)
    far = cfg.with_(sensors=(Sensor("acc_far", (0.0, 0.06, 0.5)),))  # 28 cm above the top plate
    with pytest.raises(ParameterError, match=r"\[\[sensors\]\] 'acc_far'.*expected a point on the housing.*mm away"):
        build_housing(far)
    build_housing(cfg)  # the bundled sensors lie on the walls


def test_a_folder_given_as_the_study_file_is_named_as_a_folder(tmp_path):
    from emacorr.study.config import load_study
    from emacorr.study.schema import StudyError

    with pytest.raises(StudyError, match=r"is a folder; expected a study file \(TOML\)"):
        load_study(tmp_path)


def test_fit_order_errors_name_the_order_given():
    import numpy as np

    from emacorr import Dofs, FRFSet
    from emacorr.ema import fit

    f = np.linspace(0, 500, 201)
    frf = FRFSet(f, np.ones((3, 1, f.size), complex), Dofs.from_labels(["1:+Z", "2:+Z", "3:+Z"]),
                 Dofs.from_labels(["1:+Z"]), kind="accelerance")
    with pytest.raises(ParameterError, match=r"max_order: expected at least min_order \(2\), found 1") as info:
        fit(frf, band_hz=(50.0, 300.0), max_order=1)
    assert "order_step" not in str(info.value)


def test_fe_modes_outside_the_tested_band_are_said_to_be_so():
    import numpy as np

    from emacorr import Dofs, ModeSet
    from emacorr.correlate.mac import mac
    from emacorr.correlate.pairing import pair_modes
    from emacorr.select import choose_modes

    rng = np.random.default_rng(3)
    phi = np.linalg.qr(rng.standard_normal((12, 4)))[0]
    dofs = Dofs.from_labels([f"{i + 1}:+Z" for i in range(12)])
    fe = ModeSet(np.array([500.0, 800.0, 1200.0, 2700.0]), np.full(4, 0.01), phi, dofs)
    test = ModeSet(np.array([505.0, 790.0, 1210.0]), np.full(3, 0.01), phi[:, :3], dofs)
    pairing = pair_modes(mac(test.shapes, fe.shapes), test.frequency_hz, fe.frequency_hz)
    sel = choose_modes(fe, pairing, test_band_hz=(400.0, 1500.0))
    why = {j: r for j, _, r in sel.left_out}
    assert list(sel.fe_index) == [0, 1, 2]
    assert why[3].startswith("outside the tested band (400-1500 Hz)")


def test_a_truncation_option_without_truncation_is_refused_up_front(tmp_path):
    from pathlib import Path

    from emacorr.study.config import load_study
    from emacorr.study.schema import StudyError

    src = Path(__file__).resolve().parents[2] / "measurements" / "nasa_rig_study.toml"
    text = src.read_text().replace("truncation = true", "truncation = false")
    assert "compare_modes" in text
    text = text.replace('"data/', f'"{src.parent.as_posix()}/data/')  # the bundled files, from another folder
    p = tmp_path / "study.toml"
    p.write_text(text)
    with pytest.raises(StudyError, match=r"select\.compare_modes: has an effect only with select\.truncation"):
        load_study(p, check_inputs=True)


def test_a_sweep_that_would_run_for_minutes_says_so_before_the_work():
    """Outside review: `simulate --speeds 10:5:1` ran for minutes without a word.  The RK4 step is
    set by the stiffest mode, so the steps per revolution grow as 1/rpm: at 5 rpm the two-shaft rig
    needs 1000x the steps per revolution of 5000 rpm.  The plan (no integration) is checked; a
    speed whose plan is cheap says nothing."""
    from emacorr.sim.sweep import _warn_long, split_speeds

    ms = reduce(assemble(two_shaft(n_nodes=5)), 8000.0)
    opts = RunOptions()
    for rpm, expect in (([5.0, 6.0], True), ([3000.0], False)):
        groups = split_speeds(ms, np.asarray(rpm), 1, opts)
        with warnings.catch_warnings(record=True) as w:
            warnings.simplefilter("always")
            _warn_long(groups, opts, 1)
        msg = [str(x.message) for x in w if "million speed-steps" in str(x.message)]
        assert bool(msg) is expect, (rpm, msg)
        if expect:
            assert "5 rpm" in msg[0] and "steps per revolution" in msg[0]


def test_speeds_beyond_what_the_auto_casing_band_can_hold_are_refused():
    """Outside review: 50000 rpm asked the FE solver for 58 kHz of housing modes and stalled; 1e9 rpm
    ended in an ARPACK error.  The automatic band (margin x 2 x 28 x rpm / 60) above 20 kHz is refused
    naming the speeds and the remedy; an explicit [casing] f_hi_hz is taken as given."""
    from dataclasses import replace

    spec = load_rig()
    for rpm in (50000.0, 1e9):
        with pytest.raises(ParameterError, match=r"speeds up to .* rpm .* set \[casing\] f_hi_hz"):
            casing_band_hz(spec, [rpm])
    raw = dict(spec.raw)
    raw["casing"] = dict(raw["casing"], f_hi_hz=30000.0)
    assert casing_band_hz(replace(spec, raw=raw), [50000.0]) == 30000.0


def test_a_negative_speed_step_gets_the_descending_list_advice():
    """Outside review: '3000:1000:-500' got the generic message; it now says how a descending list is written."""
    from emacorr.sim.config import parse_speeds

    with pytest.raises(ParameterError, match=r"step > 0 .* '3000:1000:500'"):
        parse_speeds("3000:1000:-500", name="--speeds")
    np.testing.assert_array_equal(parse_speeds("3000:1000:1000"), [3000.0, 2000.0, 1000.0])
