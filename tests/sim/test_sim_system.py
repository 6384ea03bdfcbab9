"""Whole-simulator checks: mesh-order lines, casing-mode crossings, two-stage example, spectra,
configuration errors, the CLI and the parallel/Dask sweeps."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from simrigs import two_shaft

from emacorr.errors import ParameterError
from emacorr.sim.config import build_rig, default_rig_path, load_rig, parse_speeds
from emacorr.sim.integrate import system_eigenvalues
from emacorr.sim.model import assemble, reduce
from emacorr.sim.simulate import RunOptions, run_batch
from emacorr.sim.spectra import amplitude_spectrum, order_amplitude
from emacorr.sim.sweep import sweep

ROOT = Path(__file__).resolve().parents[2]
FAST = RunOptions(record_revolutions=2, max_runin_revolutions=20, periodic_tolerance=0.02)


def test_spectrum_of_a_tone_over_integer_revolutions_is_exact():
    """Oracle: FACTS.md -- a tone analysed over an integer number of periods gives its exact
    amplitude with any window; RMS = 0-pk / sqrt(2)."""
    fs, n = 8192.0, 4096
    t = np.arange(n) / fs
    x = 3.0 * np.cos(2 * np.pi * 280.0 * t + 0.4) + 0.5 * np.sin(2 * np.pi * 560.0 * t) + 0.25
    for window in ("rectangular", "hann"):
        sp = amplitude_spectrum(x, fs, window=window)
        assert sp.at(280.0) == pytest.approx(3.0, rel=1e-12)
        assert sp.at(560.0) == pytest.approx(0.5, rel=1e-12)
        assert sp.rms[np.argmin(np.abs(sp.frequency_hz - 280.0))] == pytest.approx(3.0 / np.sqrt(2), rel=1e-12)
    assert amplitude_spectrum(x, fs).amplitude_0pk[0] == pytest.approx(0.25, rel=1e-12)
    # 280 Hz over a 0.5 s record = 140 periods: order 140 of a 2 Hz "revolution", 1 revolution per 0.5 s
    assert order_amplitude(x, 1, 140) == pytest.approx(3.0, rel=1e-12)
    with pytest.raises(ParameterError, match="not an integer bin"):
        order_amplitude(x, 3, 140.5)


def test_spectra_carry_mesh_order_lines():
    """Oracle: the mesh frequency is 28 x shaft speed (FACTS.md); with the tooth-pair mesh the casing
    spectrum's strongest line is the mesh frequency, its harmonics k x 28 x rpm/60 (k = 1, 2, 3) stand
    10x above the typical (median) shaft-order line, and the record is periodic: bins between shaft
    orders hold < 1 % of the mesh line."""
    ms = reduce(assemble(two_shaft(mesh="tooth", n_nodes=5, friction=0.05)), 8000.0)
    rpm = 1500.0
    r = run_batch(ms, [rpm], FAST)
    sp = r.sensor_spectrum(0)
    a = sp.amplitude_0pk.max(axis=0)
    f = sp.frequency_hz
    orders = f / (rpm / 60.0)
    mesh_lines = [int(np.argmin(np.abs(f - k * 28 * rpm / 60))) for k in (1, 2, 3)]
    band = (f > 0) & (f < 3.5 * 28 * rpm / 60)
    integer = np.abs(orders - np.round(orders)) < 1e-9
    other = band & integer & (np.abs(orders - np.round(orders / 28) * 28) > 0.5)
    between = band & ~integer
    for i in mesh_lines:
        assert a[i] > 10 * np.median(a[other])
    assert np.max(a[between]) < 0.01 * a[mesh_lines[0]]
    assert int(np.argmax(np.where(band, a, 0))) == mesh_lines[0]
    assert np.allclose(r.mesh_frequency_hz[0, 0], 700.0)


@pytest.mark.parametrize("f_mode,rpm_paper,speeds", [
    (658.0, 1410.0, np.arange(1250.0, 1551.0, 50.0)),
    (2536.0, 5434.0, np.arange(5200.0, 5801.0, 100.0)),
])
def test_casing_response_rises_at_mesh_crossing_of_casing_modes(f_mode, rpm_paper, speeds):
    """Oracle: FACTS.md -- the mesh frequency 28 rpm/60 crosses the 658 Hz mode near 1410 rpm and the
    2536 Hz mode near 5434 rpm.  A casing of known truth with exactly those two modes (weakly coupled,
    50 kg modal mass at the bores) must show its mesh-frequency response peak at the crossing of the
    COUPLED mode (its frequency from the eigenvalues of the linearised model) within one speed step,
    i.e. within 5 % of the paper's speed, and rise at least 3x above the ends of the band."""
    ms = reduce(assemble(two_shaft(mesh="tooth", n_nodes=5, casing_freqs=(658.0, 2536.0), casing_modal_mass=50.0)),
                8000.0)
    lam = system_eigenvalues(ms, 2 * np.pi * speeds.mean() / 60, mesh="mean")
    fc = np.abs(lam.imag) / (2 * np.pi)
    f_coupled = fc[np.argmin(np.abs(fc - f_mode))]
    r = run_batch(ms, speeds, FAST)
    amp = r.mesh_amplitude(1).max(axis=1)
    peak = speeds[np.argmax(amp)]
    step = speeds[1] - speeds[0]
    assert abs(peak - f_coupled * 60 / 28) <= step
    assert abs(peak - rpm_paper) / rpm_paper < 0.05
    assert amp.max() > 3 * max(amp[0], amp[-1])


def test_two_stage_three_shaft_example_shows_both_mesh_orders():
    """Oracle: stage-1 mesh order 28 and stage-2 order 30 x 28/56 = 15 per input revolution (gear ratio
    arithmetic); both lines must stand out of the casing spectra, and the static mesh loads follow the
    torque chain W2 ~ T / r_b4, W1 ~ T (z3/z4) / r_b2 (friction mu = 0.05 shifts them by a few %)."""
    spec = load_rig(ROOT / "emacorr" / "data" / "rig_two_stage.toml")
    ms = reduce(assemble(build_rig(spec)), spec.rotor_mode_cutoff_hz)
    assert np.allclose(ms.mesh_orders, [28.0, 15.0])
    r = run_batch(ms, [3000.0], RunOptions(record_revolutions=2, max_runin_revolutions=6, periodic_tolerance=0.05))
    sp = r.sensor_spectrum(0)
    a = sp.amplitude_0pk.max(axis=0)
    f = sp.frequency_hz
    med = np.median(a[(f > 10) & (f < 3000)])
    for order in (28, 15):
        i = int(np.argmin(np.abs(f - order * 3000 / 60)))
        assert a[i] > 20 * med
    rb4 = ms.meshes[1].law.base_radius_driven_m
    rb2 = ms.meshes[0].law.base_radius_driven_m
    assert r.static_mesh_force_n[1] == pytest.approx(71.77 / rb4, rel=0.05)
    assert r.static_mesh_force_n[0] == pytest.approx(71.77 / rb2, rel=0.05)


def _toml_with(tmp_path, old, new):
    text = default_rig_path().read_text()
    assert old in text
    p = tmp_path / "rig.toml"
    p.write_text(text.replace(old, new, 1))
    return p


def test_nan_in_configuration_names_the_key(tmp_path):
    p = _toml_with(tmp_path, "load_torque_nm = 71.77", "load_torque_nm = nan")
    with pytest.raises(ParameterError, match=r"drive\.load_torque_nm"):
        load_rig(p)
    p = _toml_with(tmp_path, "outer_radius_m = 0.04445", "outer_radius_m = inf")
    with pytest.raises(ParameterError, match=r"shafts\[0\]\.disks\[0\]\.outer_radius_m"):
        load_rig(p)


def test_gears_that_cannot_mesh_name_the_centre_distance(tmp_path):
    """Centre distance 120 mm against tip radii 47.6 mm: no contact -> error naming center_distance_m."""
    text = default_rig_path().read_text().replace('source = "fe"', 'source = "rigid"', 1)
    text = text.replace('name = "driver"                  # shaft 1 of the housing (smaller y)',
                        'name = "driver"\ncentre_xy_m = [-0.06, 0.0]', 1)
    text = text.replace('[[shafts]]\nname = "driven"', '[[shafts]]\nname = "driven"\ncentre_xy_m = [0.06, 0.0]', 1)
    p = tmp_path / "rig.toml"
    p.write_text(text)
    with pytest.raises(ParameterError, match=r"meshes\[0\]\.gear: .*88\.900 mm.*center_distance_m") as e:
        build_rig(load_rig(p))  # refused while reading the file, naming it and the key (issue #18)
    assert str(e.value).startswith(str(p))


def test_speed_parsing_and_bad_speeds():
    np.testing.assert_allclose(parse_speeds("500:6000:250")[[0, -1]], [500, 6000])
    assert len(parse_speeds("500:6000:250")) == 23
    for bad in ("0,1000", "1000:500:-100", "1000:500:0", "abc", "-5"):
        with pytest.raises(ParameterError, match="speeds"):
            parse_speeds(bad)
    # descending lists are accepted (issue #13 item 6): stop below start counts down, stop included
    np.testing.assert_allclose(parse_speeds("1000:500:100"), [1000, 900, 800, 700, 600, 500])
    np.testing.assert_allclose(parse_speeds("2000,1000"), [2000, 1000])


def test_descending_speed_list_sweeps_the_same_steady_states():
    """Each constant speed is its own steady state: a descending list gives the same mesh lines,
    listed ascending, as the ascending one (to the last bit: the same batched integration)."""
    from simrigs import two_shaft

    from emacorr.sim.model import assemble, reduce
    from emacorr.sim.simulate import RunOptions
    from emacorr.sim.sweep import sweep

    ms = reduce(assemble(two_shaft(n_nodes=5, casing_freqs=(700.0,), bow=0.0)), 8000.0)
    opt = RunOptions(record_revolutions=1, max_runin_revolutions=4)
    up = sweep(ms, parse_speeds("1000:2000:1000"), opt, workers=1)
    down = sweep(ms, parse_speeds("2000:1000:1000"), opt, workers=1)
    np.testing.assert_array_equal(down.speeds_rpm, [1000.0, 2000.0])
    np.testing.assert_array_equal(down.mesh_amplitude(1), up.mesh_amplitude(1))


def _syn_config(tmp_path):
    text = default_rig_path().read_text()
    text = text.replace('source = "fe"', 'source = "synthetic"\nfrequencies_hz = [658.0, 2536.0]', 1)
    text = text.replace('name = "driver"                  # shaft 1 of the housing (smaller y)',
                        'name = "driver"\ncentre_xy_m = [-0.04445, 0.115]', 1)
    text = text.replace('[[shafts]]\nname = "driven"', '[[shafts]]\nname = "driven"\ncentre_xy_m = [0.04445, 0.115]', 1)
    p = tmp_path / "rig_syn.toml"
    p.write_text(text)
    return p


def test_cli_simulate_json_and_outputs(tmp_path):
    """The CLI prints ONE JSON object with the issue's keys and writes the four outputs."""
    p = _syn_config(tmp_path)
    out = tmp_path / "out"
    r = subprocess.run([sys.executable, "-m", "emacorr", "simulate", "--config", str(p), "--speeds", "1500,3000",
                        "--revolutions", "2", "--workers", "2", "--json", "--out", str(out)],
                       capture_output=True, text=True, cwd=ROOT, timeout=600)
    assert r.returncode == 0, r.stderr
    obj = json.loads(r.stdout)
    assert set(obj) >= {"speeds_rpm", "mesh_frequency_hz", "sensors", "mesh_amplitude", "gear", "steps_per_second",
                        "elapsed_s"}
    assert obj["speeds_rpm"] == [1500.0, 3000.0]
    # which integrator ran each speed group, with its step plan (the synthetic casing has no residual: RK4)
    assert [g["speeds_rpm"] for g in obj["integration"]] in ([[1500.0, 1500.0], [3000.0, 3000.0]], [[1500.0, 3000.0]])
    assert all(g["integrator"] in ("etdrk4", "rk4") and g["steps_per_rev"] >= 28 for g in obj["integration"])
    assert obj["mesh_frequency_hz"] == pytest.approx([700.0, 1400.0])
    assert obj["sensors"] == ["acc_end", "acc_side", "acc_top"]
    assert all(len(v) == 2 and min(v) > 0 for v in obj["mesh_amplitude"].values())
    assert obj["gear"]["contact_ratio"] == pytest.approx(1.638, abs=0.005)
    assert 1.0e8 <= obj["gear"]["mean_mesh_stiffness_n_per_m"] <= 1.3e8
    for name in ("spectra.npz", "mesh_orders.csv", "summary.csv", "orbits.png", "dynamic_factor.png",
                 "waterfall_acc_top.png", "mesh_orders.png"):
        assert (out / name).stat().st_size > 0
    bad = subprocess.run([sys.executable, "-m", "emacorr", "simulate", "--config", str(p), "--speeds", "0,1000"],
                         capture_output=True, text=True, cwd=ROOT, timeout=120)
    assert bad.returncode == 2 and "--speeds" in bad.stderr


def test_parallel_sweep_equals_serial_and_dask(tmp_path):
    """The process-pool sweep (2 workers) and a Dask LocalCluster give the same numbers as one
    process (same groups, same arithmetic)."""
    ms = reduce(assemble(two_shaft(mesh="tooth", n_nodes=5)), 8000.0)
    speeds = [1000.0, 2000.0, 3000.0]
    opts = RunOptions(record_revolutions=1, max_runin_revolutions=2, min_runin_revolutions=2)
    a = sweep(ms, speeds, opts, workers=1)
    b = sweep(ms, speeds, opts, workers=2)
    assert len(b.groups) == 2
    np.testing.assert_allclose(b.speeds_rpm, speeds)
    # a group's result depends on its step plan only; compare the rows that share a plan
    for g in b.groups:
        ref = run_batch(ms, g.speeds_rpm, opts, plan=None)
        np.testing.assert_allclose(g.mesh_amplitude(1), ref.mesh_amplitude(1), rtol=1e-12)
    assert a.mesh_amplitude(1).shape == (3, 3)
    pytest.importorskip("distributed")
    from distributed import Client, LocalCluster

    with LocalCluster(n_workers=1, threads_per_worker=1, processes=False, dashboard_address=None) as cl, \
            Client(cl) as client:
        c = sweep(ms, speeds, opts, workers=2, dask_address=client)
    np.testing.assert_allclose(c.mesh_amplitude(1), b.mesh_amplitude(1), rtol=1e-12)


def test_motor_and_dynamometer_inertias_keep_the_torque_balance():
    """Oracle: torque balance -- with motor and dynamometer inertias behind torsional couplings (motor
    held by a speed-controller spring) the static mesh force is still T / r_b2, and the extra
    torsion DOFs add exactly two rotor coordinates."""
    from dataclasses import replace

    base = two_shaft(mesh="linear", n_nodes=5)
    cfg = replace(base, drive=replace(base.drive, motor_inertia_kg_m2=0.05, dyno_inertia_kg_m2=0.08))
    ps0, ps = assemble(base), assemble(cfg)
    assert ps.n_rotor == ps0.n_rotor + 2
    ms = reduce(ps, 8000.0)
    r = run_batch(ms, [2000.0], RunOptions(record_revolutions=1, max_runin_revolutions=3))
    rb2 = ms.meshes[0].law.base_radius_driven_m
    assert r.static_mesh_force_n[0] == pytest.approx(71.77 / rb2, rel=1e-9)
    assert np.all(np.isfinite(r.sensor_acc_m_s2))


@pytest.mark.slow
def test_cli_casing_modes_file_gives_the_same_result_as_the_mode_set(tmp_path):
    """A reduced casing mode set (FE housing modes 0-1.5 kHz at the bore rings and sensor nodes only)
    written to UFF 55 and read back through --casing-modes gives the same mesh-frequency response as
    the in-memory mode set (oracle: the in-memory run; UFF stores 6 significant digits -> 1e-3)."""
    from emacorr.dofs import Dofs
    from emacorr.fe import build_housing, load_config, solve_band
    from emacorr.io import write
    from emacorr.modes import ModeSet

    model = build_housing(load_config(None))
    modes = solve_band(model, 0.0, 1500.0)
    nodes = sorted({int(n) for b in model.bores for n in b.node_ids} | {int(v) for v in model.sensors.values()})
    red = modes.at(Dofs.grid(nodes, ["X", "Y", "Z"]))
    red = ModeSet(red.frequency_hz, red.damping_ratio, red.shapes, red.dofs, scaling="unit_modal_mass", source="fe")
    path = tmp_path / "casing.uff"
    write(path, modes=red)
    text = default_rig_path().read_text().replace('speeds_rpm = "500:6000:250"', 'speeds_rpm = "1500,3000"', 1)
    cfgp = tmp_path / "rig.toml"
    cfgp.write_text(text.replace("record_revolutions = 20", "record_revolutions = 2", 1))
    r = subprocess.run([sys.executable, "-m", "emacorr", "simulate", "--config", str(cfgp), "--casing-modes", str(path),
                        "--json", "--workers", "1"], capture_output=True, text=True, cwd=ROOT, timeout=600)
    assert r.returncode == 0, r.stderr
    obj = json.loads(r.stdout)
    spec = load_rig(cfgp)
    ms = reduce(assemble(build_rig(spec, casing_modes=red)), spec.rotor_mode_cutoff_hz)
    ref = sweep(ms, spec.speeds_rpm, spec.run, workers=1).mesh_amplitude(1)
    for i, s in enumerate(obj["sensors"]):
        np.testing.assert_allclose(obj["mesh_amplitude"][s], ref[:, i], rtol=1e-3)
