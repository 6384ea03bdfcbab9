"""Sensitivities: analytic (element-matrix derivatives + phi^T (dK - lambda dM) phi, Nelson's shape
derivative) against central finite differences of full FE solves, on every parameter kind.

Oracle: the finite difference of the eigen-solution itself (build_housing + solve_lowest at
p (1 +- 3e-4)), which shares no code with the sensitivity route except the model assembly.
Truncation error of the difference ~ (3e-4)^2, solver round-off ~ 1e-9: well below the 1e-4
asserted.  One small model carries every kind: springs mounting, base flanges, a rib, a lumped mass.
"""

from __future__ import annotations

import numpy as np
import pytest

from emacorr.fe import LumpedMass, Rib, build_housing, load_config, solve_lowest
from emacorr.update import apply, eigenvalue_derivatives, mac_derivative, make_parameter, matrix_derivatives
from emacorr.update.sensitivities import shape_derivatives

H = 0.04
N_MODES = 6
FD_STEP = 3e-4

KEYS = [
    "thickness.top_m", "thickness.side_m", "bores.boss_thickness_m", "material.youngs_modulus_pa",
    "material.density_kg_m3", "material.poisson_ratio", "bores.bearing_mass_kg", "masses.cap.mass_kg",
    "mounting.spring_stiffness_n_m2[2]", "mounting.spring_stiffness_n_m2", "flanges.thickness_m",
    "flanges.width_m", "ribs[0].height_m", "ribs[0].width_m",
]


@pytest.fixture(scope="module")
def cfg():
    return load_config(element_size_m=H, mounting="springs", spring_stiffness_n_m2=(2e8, 2e8, 2e8),
                       flange_width_m=0.03, ribs=(Rib("top", "x", 0.0, 0.01, 0.02),),
                       masses=(LumpedMass("cap", (0.06, -0.08, 0.22), 0.15),))


@pytest.fixture(scope="module")
def base(cfg):
    model = build_housing(cfg)
    return model, solve_lowest(model, N_MODES)


_CACHE: dict = {}


def _solve(cfg, p, value):
    key = (p.key, float(value))
    if key not in _CACHE:
        _CACHE[key] = solve_lowest(build_housing(apply(cfg, [p], [value])), N_MODES)
    return _CACHE[key]


@pytest.mark.parametrize("key", KEYS)
def test_eigenvalue_derivative_equals_finite_difference(cfg, base, key):
    model, modes = base
    p = make_parameter(cfg, key)
    dK, dM = matrix_derivatives(model, p)
    f = model.free
    lam = (2 * np.pi * np.asarray(modes.frequency_hz)) ** 2
    analytic = eigenvalue_derivatives(lam, np.asarray(modes.shapes), dK[f][:, f], dM[f][:, f])
    h = FD_STEP * p.scale
    up, dn = _solve(cfg, p, p.start + h), _solve(cfg, p, p.start - h)
    fd = ((2 * np.pi * up.frequency_hz) ** 2 - (2 * np.pi * dn.frequency_hz) ** 2) / (2 * h)
    # relative to the largest of the mode's sensitivities (a near-zero one is compared absolutely)
    ref = np.maximum(np.abs(fd), 1e-3 * np.abs(fd).max())
    assert np.max(np.abs(analytic - fd) / ref) < 1e-4, (key, analytic, fd)


def _aligned(ms, ref):
    s = np.asarray(ms.shapes)
    return s * np.sign(np.einsum("ij,ij->j", s, ref))[None, :]


@pytest.mark.parametrize("key", ["thickness.top_m", "masses.cap.mass_kg", "material.youngs_modulus_pa",
                                 "mounting.spring_stiffness_n_m2[2]", "ribs[0].height_m"])
def test_nelson_shape_derivative_equals_finite_difference(cfg, base, key):
    model, modes = base
    p = make_parameter(cfg, key)
    dK, dM = matrix_derivatives(model, p)
    f = model.free
    K, M = model.reduced()
    dK, dM = dK[f][:, f], dM[f][:, f]
    phi = np.asarray(modes.shapes)
    lam = (2 * np.pi * np.asarray(modes.frequency_hz)) ** 2
    dlam = eigenvalue_derivatives(lam, phi, dK, dM)[None, :]
    idx = np.arange(N_MODES)
    nel = shape_derivatives(K, M, lam, phi, idx, [dK], [dM], dlam, method="nelson")[0]
    h = FD_STEP * p.scale
    up, dn = _aligned(_solve(cfg, p, p.start + h), phi), _aligned(_solve(cfg, p, p.start - h), phi)
    fd = (up - dn) / (2 * h)
    err = np.linalg.norm(nel - fd, axis=0) / np.linalg.norm(fd, axis=0)
    assert err.max() < 1e-4, (key, err)
    # the MAC derivative through a random "sensor" projection, against the MAC of the FD shapes
    rng = np.random.default_rng(3)
    T = rng.standard_normal((40, phi.shape[0])) * (rng.random((40, phi.shape[0])) < 0.01)
    a = T @ phi + 0.05 * rng.standard_normal((40, N_MODES))

    def mac1(x, y):
        return np.vdot(x, y) ** 2 / (np.vdot(x, x) * np.vdot(y, y))

    for i in range(N_MODES):
        d_an = mac_derivative(a[:, i], T @ phi[:, i], (T @ nel[:, i])[:, None])[0]
        d_fd = (mac1(a[:, i], T @ up[:, i]) - mac1(a[:, i], T @ dn[:, i])) / (2 * h)
        assert abs(d_an - d_fd) <= 1e-4 * max(abs(d_fd), 1e-3 * np.abs(a).max()), (key, i, d_an, d_fd)


def test_modal_expansion_is_close_to_nelson(cfg, base):
    """The fast shape derivative (computed modes + static correction): close to Nelson's on the low modes.

    Not exact by construction (the truncated modes enter as K^-1 only); asserted to 5 % of the norm on
    the modes well below the top of the computed set.
    """
    model, _ = base
    modes = solve_lowest(model, 20)
    p = make_parameter(cfg, "thickness.top_m")
    dK, dM = matrix_derivatives(model, p)
    f = model.free
    K, M = model.reduced()
    dK, dM = dK[f][:, f], dM[f][:, f]
    phi = np.asarray(modes.shapes)
    lam = (2 * np.pi * np.asarray(modes.frequency_hz)) ** 2
    dlam = eigenvalue_derivatives(lam, phi, dK, dM)[None, :]
    idx = np.arange(5)
    nel = shape_derivatives(K, M, lam, phi, idx, [dK], [dM], dlam, method="nelson")[0]
    exp = shape_derivatives(K, M, lam, phi, idx, [dK], [dM], dlam, method="expansion")[0]
    err = np.linalg.norm(exp - nel, axis=0) / np.linalg.norm(nel, axis=0)
    assert err.max() < 0.05, err


@pytest.mark.parametrize("key", ["thickness.top_m", "bores.boss_thickness_m"])
def test_thickness_split_into_t_and_t3_parts_is_exact(cfg, base, key):
    """The estimator caches each wall group's element matrices as A t + B t^3 (membrane, shear,
    drilling, translational mass ~ t; bending, rotary inertia ~ t^3).  Exact if the Quad4 matrices
    are that polynomial: the derivative from the split made at t0 must equal the element-matrix
    central difference at another thickness (1.15 t0)."""
    model, _ = base
    p = make_parameter(cfg, key)
    cache: dict = {}
    matrix_derivatives(model, p, cache=cache)  # split at t0
    other = build_housing(apply(cfg, [p], [1.15 * p.start]))
    p2 = make_parameter(other.config, key)
    dK_c, dM_c = matrix_derivatives(other, p2, cache=cache)
    dK, dM = matrix_derivatives(other, p2)
    assert abs(dK_c - dK).max() <= 1e-7 * abs(dK).max()
    assert abs(dM_c - dM).max() <= 1e-7 * abs(dM).max()
