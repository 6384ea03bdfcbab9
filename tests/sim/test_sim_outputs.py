"""Simulator outputs against speed: dynamic transmission error and dynamic factor (issue #6, Deliver 7)."""

import numpy as np
import pytest
from simrigs import two_shaft

from emacorr.sim.harmonic import harmonic_solution, static_solution
from emacorr.sim.model import DEFAULT_ROTOR_CUTOFF_HZ, assemble, reduce
from emacorr.sim.simulate import RunOptions, run_batch

OPTS = RunOptions(record_revolutions=1, initial="static", periodic_tolerance=1e-5, max_runin_revolutions=60,
                  harmonic_split=False)


def _harmonic_mesh(ms, rpm, t):
    """Compression delta(t) and mesh force W(t) = k delta + c delta' of the linear mesh from the
    frequency-domain harmonic solution (static part + 1x imbalance/bow response)."""
    mc = ms.meshes[0]
    d = np.full(len(t), mc.delta0 + mc.h @ static_solution(ms))
    dd = np.zeros(len(t))
    for w, U in harmonic_solution(ms, rpm):
        e = np.exp(1j * w * t)
        d += np.real((mc.h @ U) * e)
        dd += np.real(1j * w * (mc.h @ U) * e)
    return d, mc.law.stiffness_n_per_m * d + mc.law.damping_n_s_per_m * dd


@pytest.mark.parametrize("rpm", [1200.0, 2400.0])
def test_dte_and_dynamic_factor_equal_the_harmonic_solution(rpm):
    """Oracle: the frequency-domain harmonic solution of the same linear model (constant mesh
    stiffness, no friction, imbalance + 0.05 mm bow at 1x).  The recorded compression along the
    line of action, its peak-to-peak value (DTE) and the dynamic factor max(W)/W_static must equal
    the harmonic solution's within 1 %; the static force carries the load, W_s = T / r_b2."""
    ms = reduce(assemble(two_shaft(n_nodes=5)), 8000.0, rotor_residual=False)  # its own harmonic solution
    r = run_batch(ms, [rpm], OPTS)
    assert r.periodic[0]
    N = r.steps_per_rev
    t = (r.runin_revolutions * N + np.arange(N)) * 60 / rpm / N
    d, W = _harmonic_mesh(ms, rpm, t)
    assert r.static_mesh_force_n[0] == pytest.approx(71.77 / ms.meshes[0].law.base_radius_driven_m, rel=1e-9)
    assert np.abs(r.mesh_delta_m[0, 0] - d).max() < 0.01 * np.ptp(d)
    assert r.dte_peak_to_peak_m()[0, 0] == pytest.approx(np.ptp(d), rel=0.01)
    assert r.dynamic_factor()[0, 0] == pytest.approx(W.max() / r.static_mesh_force_n[0], rel=0.01)
    assert r.dynamic_factor()[0, 0] > 1.05  # the bow really loads the mesh (the check is not vacuous)


def test_without_excitation_the_mesh_stays_static():
    """Oracle: with constant mesh stiffness and no imbalance, no bow, the static solution is the
    steady state: dynamic factor 1 and DTE 0 (to round-off) at any speed."""
    ms = reduce(assemble(two_shaft(n_nodes=5, imbalance=0.0, bow=0.0)), 8000.0)
    r = run_batch(ms, [1500.0, 4500.0], OPTS)
    np.testing.assert_allclose(r.dynamic_factor()[:, 0], 1.0, atol=1e-6)
    assert np.all(r.dte_peak_to_peak_m()[:, 0] < 1e-6 * r.static_delta_m[0])


@pytest.mark.slow
@pytest.mark.parametrize("cutoff_hz", [DEFAULT_ROTOR_CUTOFF_HZ, 8000.0])
def test_quasi_static_dte_equals_the_static_transmission_error(cutoff_hz):
    """Oracle: emacorr.sim.gear.static_transmission_error (the gear engineer's load-sharing solver,
    independent of the integrator).  At 120 rpm the mesh frequency (56 Hz) lies far below every
    mode of the two-shaft rig with a rigid casing and the load torque acts directly on the driven
    gear, so the mesh force stays W = T / r_b and the dynamic compression along the line of action
    must follow the static one: DTE peak-to-peak within 2 % of the STE (1.40 um with the 23/25 um
    relief), mean force within 0.1 % of W, dynamic factor within 1 % of 1, and -- friction off --
    a mesh-force ripple below 0.5 % of W (quasi-statically W = T / r_b at every position; what is
    left is the dynamic response of the rig's lowest modes at 56 Hz: measured 6.5 N peak-to-peak
    with the default 12 kHz basis, 5.9 N with 8 kHz, 8.4 N with all modes).

    The DEFAULT basis (12 kHz cut-off) and a coarser one (8 kHz), both with the rotor residual
    flexibility (the modes above the cut-off as static coordinates, condense.py).  Without it
    (plain truncation) the 8 kHz basis lacks the local shaft compliance at the gear: DTE 36 % low
    (0.90 um; issue #6 audit) and a mesh-force ripple of 70 N peak-to-peak (the 12 kHz basis of
    this 5-node rig holds nearly every mode: its plain truncation is within 0.5 %)."""
    from emacorr.sim.gear import static_transmission_error

    cfg = two_shaft(mesh="tooth", n_nodes=5, casing_freqs=None, imbalance=0.0, bow=0.0)
    ps = assemble(cfg)
    ste = static_transmission_error(cfg.meshes[0].gear, cfg.drive.load_torque_nm)
    opts = RunOptions(record_revolutions=1, max_runin_revolutions=10, periodic_tolerance=0.05)
    r = run_batch(reduce(ps, cutoff_hz), [120.0], opts)
    W = r.nominal_mesh_force_n[0]
    assert r.periodic[0]
    assert r.dte_peak_to_peak_m()[0, 0] == pytest.approx(ste.peak_to_peak_m, rel=0.02)
    assert r.mesh_delta_m[0, 0].mean() == pytest.approx(ste.delta_m.mean(), rel=0.005)
    assert r.mesh_force_n[0, 0].mean() == pytest.approx(W, rel=1e-3)
    assert r.dynamic_factor()[0, 0] == pytest.approx(1.0, abs=0.01)
    ripple = np.ptp(r.mesh_force_n[0, 0])
    assert ripple < 5e-3 * W, ripple                        # measured 6.5 N (12 kHz) / 5.9 N (8 kHz) of 1718 N
    if cutoff_hz == 8000.0:                                 # what the residual repairs
        plain = run_batch(reduce(ps, cutoff_hz, rotor_residual=False), [120.0], opts)
        assert plain.dte_peak_to_peak_m()[0, 0] < 0.8 * ste.peak_to_peak_m
        assert np.ptp(plain.mesh_force_n[0, 0]) > 5 * ripple


def _synthetic_rig(tmp_path):
    """The default NASA rig with a synthetic two-mode casing (658 / 2536 Hz; no FE solve)."""
    from emacorr.sim.config import default_rig_path

    text = default_rig_path().read_text()
    text = text.replace('source = "fe"', 'source = "synthetic"\nfrequencies_hz = [658.0, 2536.0]', 1)
    text = text.replace('name = "driver"                  # shaft 1 of the housing (smaller y)',
                        'name = "driver"\ncentre_xy_m = [-0.04445, 0.115]', 1)
    text = text.replace('[[shafts]]\nname = "driven"', '[[shafts]]\nname = "driven"\ncentre_xy_m = [0.04445, 0.115]', 1)
    p = tmp_path / "rig_syn.toml"
    p.write_text(text)
    return p


def test_cli_output_files_hold_the_json_numbers_and_the_waterfall_its_order_lines(tmp_path, capsys):
    """Synthetic truth (the run's own JSON, and the definitions): mesh_orders.csv at harmonic 1 holds
    the JSON mesh amplitude at f = 28 x rpm / 60 and its level 20 log10(a / 1e-6) dB; spectra.npz
    holds the full spectra on the grid rpm/60/revolutions, equal to the mesh line within the float16
    dB resolution (0.07 dB = 0.8 %); summary.csv repeats the JSON amplitudes and dynamic factor;
    the waterfall's dashed lines are f = k x 28 x rpm / 60 (k = 1..3)."""
    import json

    import pandas as pd

    from emacorr.cli import main
    from emacorr.cli._sim_outputs import load_spectra
    from emacorr.report.sim_plots import plot_waterfall

    out = tmp_path / "out"
    rc = main(["simulate", "--config", str(_synthetic_rig(tmp_path)), "--speeds", "1500,3000", "--revolutions", "2",
               "--workers", "1", "--json", "--out", str(out)])
    cap = capsys.readouterr()
    assert rc == 0, cap.err
    obj = json.loads(cap.out)
    assert not (out / "spectra.csv").exists()
    mo = pd.read_csv(out / "mesh_orders.csv")
    sp = load_spectra(out / "spectra.npz")
    assert sp["sensors"] == obj["sensors"]
    top = sp["sensors"].index("acc_top")
    for b, rpm in enumerate(obj["speeds_rpm"]):
        row = mo[(mo.speed_rpm == rpm) & (mo.sensor == "acc_top") & (mo.harmonic == 1)]
        assert len(row) == 1 and row.order.iloc[0] == 28
        assert row.frequency_hz.iloc[0] == pytest.approx(obj["mesh_frequency_hz"][b], rel=1e-8)
        a = obj["mesh_amplitude"]["acc_top"][b]
        assert row.amplitude_0pk_m_s2.iloc[0] == pytest.approx(a, rel=1e-8)
        assert row.level_db_re_1um_s2.iloc[0] == pytest.approx(20 * np.log10(a / 1e-6), abs=1e-4)
        f, amp = sp["spectra"][b]
        np.testing.assert_allclose(np.diff(f), rpm / 60 / 2, rtol=1e-9)
        k = int(np.argmin(abs(f - obj["mesh_frequency_hz"][b])))
        assert f[k] == pytest.approx(obj["mesh_frequency_hz"][b], rel=1e-9)
        assert amp[top, k] == pytest.approx(a, rel=8e-3)
    summ = pd.read_csv(out / "summary.csv")
    np.testing.assert_allclose(summ.speed_rpm, obj["speeds_rpm"])
    for s in obj["sensors"]:
        np.testing.assert_allclose(summ[f"{s}_mesh_0pk_m_s2"], obj["mesh_amplitude"][s], rtol=1e-6)
    np.testing.assert_allclose(summ.dynamic_factor_1, obj["dynamic_factor"], rtol=1e-6)

    f = np.linspace(0, 5000, 11)
    spectra = [(f, np.ones((1, f.size))), (f, np.ones((1, f.size)))]
    ax = plot_waterfall([1500.0, 3000.0], spectra, mesh_orders=(28,))
    dashed = [ln for ln in ax.get_lines() if ln.get_linestyle() == "--"]
    assert len(dashed) == 3
    for k, ln in enumerate(dashed, start=1):
        np.testing.assert_allclose(ln.get_xdata(), k * 28 * np.asarray(ln.get_ydata()) / 60.0)
    import matplotlib.pyplot as plt

    plt.close("all")
