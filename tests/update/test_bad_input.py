"""Bad input to model updating: each a clear error (or warning) naming what is wrong (issue #12)."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from emacorr.errors import EmacorrWarning, ParameterError
from emacorr.fe import LumpedMass, build_housing, load_config, solve_band
from emacorr.modes import ModeSet
from emacorr.update import make_parameter, parse_parameter, update

H = 0.04


@pytest.fixture(scope="module")
def cfg():
    # a lumped mass on the clamped bottom edge: its DOFs are fixed, so no mode depends on it
    return load_config(element_size_m=H, masses=(LumpedMass("on_clamp", (0.0, -0.15, 0.0), 0.1),))


@pytest.fixture(scope="module")
def self_test(cfg):
    """The model's own modes on its own DOFs (label mapping): a perfect 'test'."""
    m = build_housing(cfg)
    return solve_band(m, 0.0, 2000.0)


def test_unknown_key_names_it_and_lists_the_keys(cfg):
    with pytest.raises(ParameterError, match=r"--parameter 'thickness\.roof_m'.*unknown key path.*thickness\.top_m"):
        parse_parameter(cfg, "thickness.roof_m")


def test_mesh_changing_key_is_refused(cfg):
    with pytest.raises(ParameterError, match=r"'box\.height_z_m'.*changes the mesh"):
        make_parameter(cfg, "box.height_z_m")
    with pytest.raises(ParameterError, match=r"mesh"):
        make_parameter(cfg, "mesh.element_size_m")


def test_bounds_that_exclude_the_start_value(cfg):
    with pytest.raises(ParameterError, match=r"thickness\.top_m.*bounds 0\.007:0\.008 exclude the start value 0\.00635"):
        parse_parameter(cfg, "thickness.top_m:0.007:0.008")
    with pytest.raises(ParameterError, match=r"KEY:LO:HI"):
        parse_parameter(cfg, "thickness.top_m:0.007")
    with pytest.raises(ParameterError, match=r"LO and HI must be numbers"):
        parse_parameter(cfg, "thickness.top_m:a:b")


def test_parameter_the_modes_do_not_depend_on(cfg, self_test):
    # a spring stiffness of a clamped housing: refused when the parameter is made
    with pytest.raises(ParameterError, match=r"spring_stiffness_n_m2.*clamped.*do not depend"):
        make_parameter(cfg, "mounting.spring_stiffness_n_m2")
    # a mass on clamped DOFs: found by its zero sensitivity
    params = [make_parameter(cfg, "thickness.top_m"), make_parameter(cfg, "masses.on_clamp.mass_kg")]
    with pytest.raises(ParameterError, match=r"do not depend on parameter\(s\) \['masses\.on_clamp\.mass_kg'\]"):
        update(cfg, params, self_test, max_iterations=1)


def test_fewer_pairs_than_parameters(cfg, self_test):
    two = self_test.select([0, 1])
    params = [make_parameter(cfg, k) for k in ("thickness.top_m", "thickness.side_m", "thickness.end_m")]
    with pytest.raises(ParameterError, match=r"2 test-FE pairs .* for 3 parameters"):
        update(cfg, params, two)


def test_unknown_mass_name_and_index(cfg):
    with pytest.raises(ParameterError, match=r"no lumped mass named 'cap'.*on_clamp"):
        make_parameter(cfg, "masses.cap.mass_kg")
    with pytest.raises(ParameterError, match=r"1 \[\[masses\]\] entries"):
        make_parameter(cfg, "masses[3].mass_kg")
    with pytest.raises(ParameterError, match=r"position is not differentiable"):
        make_parameter(cfg, "masses[0].xyz_m")


def test_correlated_parameters_warn_not_identifiable():
    """E and rho move every frequency by the same factor (f ~ sqrt(E / rho)) and leave the shapes
    alone when no lumped mass breaks the scaling (bearing masses 0 here): only E / rho is
    identifiable; the update must say so (a singular value below the prior's)."""
    cfg = load_config(element_size_m=H, bearing_mass_kg=0.0)
    self_test = solve_band(build_housing(cfg), 0.0, 2000.0)
    params = [make_parameter(cfg, "material.youngs_modulus_pa"), make_parameter(cfg, "material.density_kg_m3")]
    test = ModeSet(np.asarray(self_test.frequency_hz) * 1.02, self_test.damping_ratio, self_test.shapes,
                   self_test.dofs, scaling="arbitrary")
    with warnings.catch_warnings(record=True) as rec:
        warnings.simplefilter("always")
        res = update(cfg, params, test, max_iterations=6)
    msgs = [str(w.message) for w in rec if issubclass(w.category, EmacorrWarning)]
    assert any("not identifiable" in m and "material.youngs_modulus_pa" in m and "material.density_kg_m3" in m
               for m in msgs), msgs
    # E/rho is what the frequencies fix: +4 % (f ~ sqrt(E/rho), f up 2 %)
    ratio = (res.values[0] / res.values[1]) / (res.start[0] / res.start[1])
    assert abs(ratio - 1.02**2) < 2e-3
    assert abs(res.correlation[0, 1]) > 0.9
