"""Issue #18: the inputs a user tries -- zero and light load torque, reversed torque, another tooth count."""

from __future__ import annotations

import json
import math
import warnings
from dataclasses import replace

import numpy as np
import pytest
from test_sim_config_errors import _rig

from emacorr.cli import main
from emacorr.errors import EmacorrWarning, ParameterError
from emacorr.sim.bearings import Bearing
from emacorr.sim.config import build_rig, load_rig
from emacorr.sim.gear import GearPairSpec, static_transmission_error
from emacorr.sim.model import Drive, GearboxConfig, MeshSpec, assemble, reduce
from emacorr.sim.rotor import Disk, Shaft
from emacorr.sim.simulate import RunOptions, run_batch


def test_zero_torque_sweep_finishes_with_finite_spectra_and_a_null_dynamic_factor(tmp_path, capsys):
    p = _rig(tmp_path, "load_torque_nm = 71.77", "load_torque_nm = 0.0")
    out = tmp_path / "out"
    rc = main(["simulate", "--config", str(p), "--speeds", "1500,5500", "--revolutions", "2", "--json",
               "--out", str(out)])
    cap = capsys.readouterr()
    assert rc == 0
    d = json.loads(cap.out)
    assert d["dynamic_factor"] == [None, None]
    assert d["gear"]["nominal_mesh_force_n"] == 0.0 and d["gear"]["static_te_peak_to_peak_m"] is None
    assert len(d["contact_loss_fraction"]) == 2 and all(0.0 <= x <= 1.0 for x in d["contact_loss_fraction"])
    for s in d["sensors"]:
        assert all(math.isfinite(x) for k in ("1", "2", "3") for x in d["order_amplitude"][s][k])
    # ONE warning, saying why, and that back-flank contact is not modelled
    warn = [l for l in cap.err.splitlines() if "dynamic factor undefined" in l]
    assert len(warn) == 1 and "back-flank" in warn[0]
    # CSV: the dynamic factor blank, mesh orders and spectra finite
    rows = (out / "summary.csv").read_text().splitlines()
    head = rows[0].split(",")
    i = head.index("dynamic_factor_1")
    assert [r.split(",")[i] for r in rows[1:]] == ["", ""]
    orders = np.genfromtxt(out / "mesh_orders.csv", delimiter=",", skip_header=1, usecols=(5, 6, 7))
    assert orders.size and np.all(np.isfinite(orders))
    from emacorr.cli._sim_outputs import load_spectra

    spec = load_spectra(out / "spectra.npz")["spectra"]
    assert len(spec) == 2 and all(np.all(np.isfinite(a)) for _, a in spec)


def test_reversed_torque_is_refused_with_the_reason(tmp_path):
    p = _rig(tmp_path, "load_torque_nm = 71.77", "load_torque_nm = -71.77")
    with pytest.raises(ParameterError, match=r"drive\.load_torque_nm: .*coast flanks.*swap input_shaft") as e:
        build_rig(load_rig(p))
    assert str(e.value).startswith(str(p))


def test_tooth_count_message_names_the_key_and_the_centre_distance_needed(tmp_path):
    """28/42 teeth in the default FE housing (bores 88.9 mm apart): the message names the TOML key of
    the gear, the housing key that sets the bore spacing and m (z1 + z2) / 2 = 111.125 mm."""
    text = (tmp_path / "x").parent.joinpath("rig.toml")
    from emacorr.sim.config import default_rig_path

    text.write_text(default_rig_path().read_text().replace(
        "friction_coefficient = 0.05 ", "teeth_driven = 42\nfriction_coefficient = 0.05 ", 1))
    with pytest.raises(ParameterError) as e:
        build_rig(load_rig(text))
    msg = str(e.value)
    assert msg.startswith(f"{text}: meshes[0].gear")
    assert "GearPairSpec" not in msg
    assert "[bores] centre_distance_m = 0.111125" in msg and "111.125 mm" in msg and "88.900 mm" in msg


def test_tooth_count_message_with_centres_in_the_rig_file(tmp_path):
    p = _rig(tmp_path, "friction_coefficient = 0.05", "teeth_driven = 42\nfriction_coefficient = 0.05")
    with pytest.raises(ParameterError, match=r"meshes\[0\]\.gear: teeth 28/42 .* 111\.125 mm .*centre_xy_m"):
        build_rig(load_rig(p))


def _stiff_pair(torque_nm: float, mu: float = 0.0) -> GearboxConfig:
    """A near single-degree-of-freedom mesh: 28/28 NASA gears on short stiff shafts and stiff bearings,
    rigid casing, no imbalance or bow; the mesh excitation is the transmission error alone."""
    cd = 0.0889
    z = np.array([-0.05, -0.025, 0.0, 0.025, 0.05])
    shafts = tuple(Shaft(nm, z, 0.06, centre_xy_m=(x, 0.0),
                         disks=(Disk.solid(2, 0.04445, 0.00635, inner_radius_m=0.015, name=f"g{k}"),))
                   for k, (nm, x) in enumerate((("driver", -cd / 2), ("driven", cd / 2))))
    kb = np.diag([5e9, 5e9, 1e9])
    brs = tuple(Bearing(f"{s}{n}", s, n, f"{s}{n}", kb) for s in ("driver", "driven") for n in (1, 3))
    ms = MeshSpec("m", "driver", 2, "driven", 2, gear=GearPairSpec(friction_coefficient=mu))
    return GearboxConfig(shafts, brs, (ms,), Drive("driver", 0, "driven", 4, load_torque_nm=torque_nm))


def test_light_load_loses_contact_where_the_static_deflection_is_below_the_te_response():
    """Closed form: a mesh of stiffness k, equivalent mass m_e (``J / r_b^2`` in series) and damping
    ratio zeta excited by its static TE harmonics e_n (n = 1..5) at frequency ratios n r has the
    dynamic mesh force ``k sum_n e_n |H(n r) - 1|`` at most and ``k (e_1 |H(r) - 1| - sum_{n>1} ...)``
    at least, ``H = 1 / (1 - x^2 + 2 j zeta x)`` (the compression follows ``H e``, the force is
    ``k (delta - e)``).  Contact is lost when the dynamic force exceeds the static one, i.e. when the
    static deflection ``W_s / k`` is below the lower bound, and kept when it is above the upper bound.
    The TE harmonics come from the FFT of the static TE over one cycle (all of them: at light load the
    relieved TE has sharp corners).  At 5 % torque the relieved TE harmonic (4.4 um) is six times the
    static deflection (0.73 um): contact is lost at the mesh resonance (r = 1); at 25 % torque it is
    kept at r = 0.1, at 100 % torque at r = 1."""
    rows = {}
    for frac, ratios in ((0.05, (1.0,)), (0.25, (0.1,)), (1.0, (1.0,))):
        cfg = _stiff_pair(71.77 * frac)
        msys = reduce(assemble(cfg), 40000.0)
        law = msys.meshes[0].law
        jd = msys.physical.M[cfg_idx(msys, "driver"), cfg_idx(msys, "driver")]
        jn = msys.physical.M[cfg_idx(msys, "driven"), cfg_idx(msys, "driven")]
        me = 1 / (law.base_radius_driver_m**2 / jd + law.base_radius_driven_m**2 / jn)
        fm = math.sqrt(law.k_mean_n_per_m / me) / (2 * math.pi)
        w_s = 71.77 * frac / law.base_radius_driven_m
        ste = static_transmission_error(law.table.spec, w_s * law.base_radius_driver_m, n_positions=2048)
        e = 2 * np.abs(np.fft.rfft(ste.delta_m))[1:] / len(ste.delta_m)
        zeta = law.table.spec.mesh_damping_ratio
        r = run_batch(msys, np.array(ratios) * fm * 60 / 28, RunOptions(record_revolutions=4, max_runin_revolutions=12))
        for j, ratio in enumerate(ratios):
            amp = [en * abs(1 / (1 - (n * ratio) ** 2 + 2j * zeta * n * ratio) - 1) for n, en in enumerate(e, 1)]
            d_s = w_s / law.k_mean_n_per_m
            verdict = "lost" if d_s < amp[0] - sum(amp[1:]) else "kept" if d_s > sum(amp) else "unclear"
            rows[frac, ratio] = (verdict, float(r.contact_loss_fraction()[j, 0]))
    assert [v for v, _ in rows.values()] == ["lost", "kept", "kept"], rows  # the closed form
    for key, (verdict, lost) in rows.items():
        assert (lost > 0.01) if verdict == "lost" else (lost == 0.0), (key, lost)


def cfg_idx(msys, shaft):
    return msys.rotor_labels.index(f"{shaft}:2:theta_t")


def test_light_load_dynamic_factor_is_referred_to_t_over_rb():
    """The dynamic factor's reference is T / r_b (torque balance), not the friction-lowered static force."""
    cfg = _stiff_pair(71.77, mu=0.05)
    msys = reduce(assemble(cfg), None)
    r = run_batch(msys, [3000.0], RunOptions(record_revolutions=2))
    rb = msys.meshes[0].law.base_radius_driven_m
    assert r.nominal_mesh_force_n[0] == pytest.approx(71.77 / rb, rel=1e-9)
    assert r.static_mesh_force_n[0] < r.nominal_mesh_force_n[0]  # friction carries part of the torque at s = 0
    with warnings.catch_warnings():
        warnings.simplefilter("error", EmacorrWarning)
        df = r.dynamic_factor()
    assert df[0, 0] == pytest.approx(r.mesh_force_n.max() / (71.77 / rb), rel=1e-9)
    z = replace(cfg, drive=replace(cfg.drive, load_torque_nm=0.0))
    r0 = run_batch(reduce(assemble(z), None), [3000.0], RunOptions(record_revolutions=2))
    with pytest.warns(EmacorrWarning, match="dynamic factor undefined"):
        assert np.isnan(r0.dynamic_factor()[0, 0])
