"""Sensitivities of the housing's eigenvalues and mode shapes to the updating parameters.

Matrix derivatives (:func:`matrix_derivatives`) come from the element routines of
:mod:`emacorr.fe.elements`, on the elements the parameter touches only:

* ``shell_thickness``: a Quad4 shell is not linear in its thickness (membrane and transverse
  shear ~ t, bending ~ t^3, rotary inertia ~ t^3), so dK/dt and dM/dt of the wall group are a
  central difference of the group's element matrices at ``t (1 +- 1e-4)``: the matrices are
  polynomials of degree 3 in t, so the step error is ``(1e-4)^2 / 3`` relative, far below what
  the eigen-solver resolves;
* ``youngs_modulus``: K of shells and beams is homogeneous of degree 1 in E (G = E / 2(1 + nu)):
  dK/dE = (K - K_springs) / E exactly; ``density``: dM/drho = (M - M_point) / rho;
* ``point_mass`` / ``bearing_mass``: the unit point-mass matrix at the mass's node / ring;
* ``spring``: K of the mounting springs is linear in k: the springs' own matrix per unit k;
* ``beam_section``: central difference of the line's BeamC element matrices;
* ``poisson_ratio``: central difference of the whole assembly (the only kind without a cheaper route).

Eigenvalue derivative (mass-normalised phi, free DOFs): ``dlambda = phi^T (dK - lambda dM) phi``.
Shape derivatives: Nelson's method (exact, one sparse factorisation per mode) or a modal
expansion over the computed modes plus a static correction for the truncated ones
(one factorisation of K for all modes; approximate: the truncation error is of the order of
lambda_i / lambda_trunc).  :func:`mac_derivative` turns them into d MAC / dp at the test DOFs.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as sla

from .._blas import blas_threads
from ..errors import ParameterError
from ..fe.eigen import _factor
from ..fe.elements import beam_matrices, point_mass_matrix, shell_matrices, spring_matrices, to_csr
from ..fe.model import FEModel, _rect_torsion
from .parameters import WALL_CODES, Parameter, apply, current_value

__all__ = ["REL_STEP", "eigenvalue_derivatives", "mac_derivative", "matrix_derivatives", "shape_derivatives"]

#: relative step of the central differences on element matrices
REL_STEP = 1e-4


def _sym(A: sp.spmatrix) -> sp.csr_matrix:
    return ((A + A.T) * 0.5).tocsr()


def _block(model: FEModel, kind: str):
    for b in model.geometry.elements:
        if b.type == kind:
            return b
    return None


def _n_mesh(model: FEModel) -> int:
    return model.n_nodes - len(model.boundary.ground_node_ids)


def _shell_group(model: FEModel, p: Parameter):
    blk = _block(model, "quad4")
    sel = np.isin(np.asarray(blk.properties), WALL_CODES[p.target.field])
    g = model.geometry
    conn = g.node_index(np.asarray(blk.connectivity)[sel].ravel()).reshape(-1, 4)
    return conn, np.asarray(model.shell_thickness_m)[sel]


def _shell_KM(model: FEModel, conn, t):
    E, nu, rho = model.material
    k, m = shell_matrices(np.array(model.geometry.xyz_m), conn, t, youngs_modulus_pa=E, poisson_ratio=nu,
                          density_kg_m3=rho)
    return to_csr([k], model.n_dof), to_csr([m], model.n_dof)


def _shell_diff(model: FEModel, p: Parameter, cache: dict | None = None):
    """dK/dt, dM/dt of the wall group.  With a ``cache`` (one update run: same mesh, same E, nu, rho),
    the group's matrices are split once into their t and t^3 parts (membrane, transverse shear,
    drilling and translational mass ~ t; bending and rotary inertia ~ t^3: Quad4 with an isotropic
    plate property), so later derivatives cost no element loop: dK/dt = A + 3 B t^2."""
    conn, t = _shell_group(model, p)
    t0 = float(t[0]) if len(t) else p.scale
    key = ("shell", p.key, model.material)
    if cache is not None and key in cache:
        (AK, BK), (AM, BM) = cache[key]
        return _sym(AK + 3 * t0**2 * BK), _sym(AM + 3 * t0**2 * BM)
    if cache is not None:
        K1, M1 = _shell_KM(model, conn, t)
        K2, M2 = _shell_KM(model, conn, 2.0 * t)
        # K(t) = A t + B t^3 at t0 and 2 t0
        BK, BM = (K2 / 2.0 - K1) / (3.0 * t0**3), (M2 / 2.0 - M1) / (3.0 * t0**3)
        AK, AM = K1 / t0 - BK * t0**2, M1 / t0 - BM * t0**2
        cache[key] = ((AK, BK), (AM, BM))
        return _sym(AK + 3 * t0**2 * BK), _sym(AM + 3 * t0**2 * BM)
    h = REL_STEP * p.scale
    Kp, Mp = _shell_KM(model, conn, t + h)
    Km, Mm = _shell_KM(model, conn, t - h)
    return _sym((Kp - Km) / (2 * h)), _sym((Mp - Mm) / (2 * h))


def _springs_K(model: FEModel, unit_component: int | None):
    blk = _block(model, "spring")
    if blk is None or not model.springs:
        raise ParameterError("the model has no mounting springs")
    conn = model.geometry.node_index(np.asarray(blk.connectivity).ravel()).reshape(-1, 2)
    kn = np.asarray(model.springs[0][1], float)
    cfg = model.config
    if unit_component is None:
        return _sym(to_csr([spring_matrices(conn, kn)], model.n_dof))
    k = float(cfg.spring_stiffness_n_m2[unit_component])
    if k <= 0:
        raise ParameterError(f"spring stiffness component [{unit_component}] is 0: its tributary lengths are "
                             "unknown; start from a value > 0")
    unit = np.zeros_like(kn)
    unit[:, unit_component] = kn[:, unit_component] / k
    return _sym(to_csr([spring_matrices(conn, unit)], model.n_dof))


def _point_mass_M(model: FEModel) -> sp.csr_matrix:
    ids, kg = model.point_masses
    if len(ids) == 0:
        return sp.csr_matrix((model.n_dof, model.n_dof))
    return to_csr([point_mass_matrix(model.geometry.node_index(ids), kg)], model.n_dof)


def _beam_diff(model: FEModel, p: Parameter):
    t = p.target
    prefix = "flange_" if t.field.startswith("flange") else f"rib{t.index + 1}_"
    secs = [s for s in model.beam_sections if s.name.startswith(prefix)]
    if not secs:
        raise ParameterError(f"parameter {p.key!r}: the model has no beam elements for it")
    blk = _block(model, "beam2")
    g = model.geometry
    E, nu, rho = model.material
    h = REL_STEP * p.scale
    Kd = sp.csr_matrix((model.n_dof, model.n_dof))
    Md = Kd.copy()
    eids = np.asarray(blk.ids)
    for s in secs:
        rows = np.flatnonzero(np.isin(eids, s.element_ids))
        conn = g.node_index(np.asarray(blk.connectivity)[rows].ravel()).reshape(-1, 2)
        for sgn in (1.0, -1.0):
            w, hh = s.width_m, s.height_m
            if t.sub == "width_m" or t.field == "flange_width_m":
                w = w + sgn * h
            else:
                hh = hh + sgn * h
            k, m = beam_matrices(np.array(g.xyz_m), conn, area_m2=w * hh, iyy_m4=hh * w**3 / 12, izz_m4=w * hh**3 / 12,
                                 j_m4=_rect_torsion(w, hh), orientation=s.orientation, youngs_modulus_pa=E,
                                 poisson_ratio=nu, density_kg_m3=rho)
            Kd = Kd + sgn * to_csr([k], model.n_dof) / (2 * h)
            Md = Md + sgn * to_csr([m], model.n_dof) / (2 * h)
    return _sym(Kd), _sym(Md)


def _assembly_diff(model: FEModel, p: Parameter):
    from ..fe.model import build_housing

    h = REL_STEP * p.scale
    v = current_value(model.config, p.target)
    cp = build_housing(apply(model.config, [p], [v + h]))
    cm = build_housing(apply(model.config, [p], [v - h]))
    if cp.n_dof != model.n_dof or cm.n_dof != model.n_dof:
        raise ParameterError(f"parameter {p.key!r}: changing it changes the mesh")
    return _sym((cp.K - cm.K) / (2 * h)), _sym((cp.M - cm.M) / (2 * h))


def matrix_derivatives(model: FEModel, p: Parameter, *, cache: dict | None = None) -> tuple[sp.csr_matrix, sp.csr_matrix]:
    """(dK/dp, dM/dp) on all DOFs of ``model`` (built from ``model.config``), in SI per unit of ``p``.

    ``cache``: a dict kept over one updating run on one mesh (see :func:`_shell_diff`); None
    differentiates the element matrices afresh (central difference)."""
    if model.config is None:
        raise ParameterError("matrix_derivatives: the model was not built from a HousingConfig")
    n = model.n_dof
    zero = sp.csr_matrix((n, n))
    kind, t = p.kind, p.target
    g = model.geometry
    if kind == "shell_thickness":
        return _shell_diff(model, p, cache)
    if kind == "youngs_modulus":
        K = model.K
        if model.springs:
            K = K - _springs_K(model, None)
        return _sym(K / model.material[0]), zero
    if kind == "density":
        return zero, _sym((model.M - _point_mass_M(model)) / model.material[2])
    if kind == "point_mass":
        lm = model.config.masses[t.index]
        xyz = np.asarray(g.xyz_m)[: _n_mesh(model)]
        row = int(np.argmin(np.linalg.norm(xyz - np.asarray(lm.xyz_m)[None, :], axis=1)))
        return zero, to_csr([point_mass_matrix([row], [1.0])], n)
    if kind == "bearing_mass":
        parts = [point_mass_matrix(g.node_index(b.node_ids), np.full(len(b.node_ids), 1.0 / len(b.node_ids)))
                 for b in model.bores]
        return zero, to_csr(parts, n)
    if kind == "spring":
        if not model.springs:
            raise ParameterError(f"parameter {p.key!r}: the model has no mounting springs")
        if t.index < 0:
            return _springs_K(model, None) / float(model.config.spring_stiffness_n_m2[0]), zero
        return _springs_K(model, t.index), zero
    if kind == "beam_section":
        return _beam_diff(model, p)
    return _assembly_diff(model, p)


def eigenvalue_derivatives(lam: np.ndarray, phi: np.ndarray, dK: sp.spmatrix, dM: sp.spmatrix) -> np.ndarray:
    """d lambda_i / dp = phi_i^T (dK - lambda_i dM) phi_i for mass-normalised ``phi`` (n, m) on the
    DOFs of ``dK``, ``dM`` (free DOFs)."""
    return np.einsum("ij,ij->j", phi, dK @ phi) - lam * np.einsum("ij,ij->j", phi, dM @ phi)


def shape_derivatives(K, M, lam, phi, modes, dKs, dMs, dlams, *, method: str = "expansion", all_lam=None,
                      all_phi=None) -> np.ndarray:
    """d phi / dp for the modes ``modes`` (indices into ``lam``/``phi``), per parameter.

    ``dKs``, ``dMs`` lists (one per parameter) of free-DOF matrices; ``dlams`` (n_par, n_modes_all).
    Returns (n_par, n_dof, len(modes)).  ``method``: "nelson" (exact) or "expansion" (computed
    modes + static correction with K^-1; needs K regular, i.e. a supported model).
    """
    K = sp.csc_matrix(K)
    M = sp.csr_matrix(M)
    n = K.shape[0]
    npar = len(dKs)
    out = np.zeros((npar, n, len(modes)))
    if method == "nelson":
        for c, i in enumerate(modes):
            ph = phi[:, i]
            k = int(np.argmax(np.abs(ph)))
            keep = np.r_[0:k, k + 1:n]
            A = (K - lam[i] * M).tocsc()[keep][:, keep]
            with blas_threads(1):
                lu = sla.splu(A.tocsc())
            Mph = M @ ph
            F = np.column_stack([-(dKs[q] @ ph - lam[i] * (dMs[q] @ ph)) + dlams[q, i] * Mph for q in range(npar)])
            v = np.zeros((n, npar))
            v[keep] = lu.solve(F[keep])
            for q in range(npar):
                cc = -ph @ (M @ v[:, q]) - 0.5 * ph @ (dMs[q] @ ph)
                out[q, :, c] = v[:, q] + cc * ph
        return out
    if method != "expansion":
        raise ParameterError(f"shape_derivatives: method expected 'nelson' or 'expansion', found {method!r}")
    L = lam if all_lam is None else all_lam
    P = phi if all_phi is None else all_phi
    if np.any(L <= 0):
        raise ParameterError("shape_derivatives: the 'expansion' method needs a supported model (K regular); "
                             "use method='nelson'")
    with blas_threads(1):
        lu = _factor(K)
    for q in range(npar):
        G = np.column_stack([dKs[q] @ phi[:, i] - lam[i] * (dMs[q] @ phi[:, i]) for i in modes])  # (n, nm)
        PG = P.T @ G  # (n_all, nm)
        static = -lu.solve(G) + P @ (PG / L[:, None])
        for c, i in enumerate(modes):
            d = L - lam[i]
            coef = np.where(np.abs(d) > 1e-9 * max(lam[i], 1.0), -PG[:, c] / np.where(d == 0, 1, d), 0.0)
            self_term = -0.5 * phi[:, i] @ (dMs[q] @ phi[:, i])
            out[q, :, c] = P @ coef + static[:, c] + self_term * phi[:, i]
    return out


def mac_derivative(a: np.ndarray, b: np.ndarray, db: np.ndarray) -> np.ndarray:
    """d MAC(a, b) for a test shape ``a`` (n,), real FE shape ``b`` (n,), shape derivatives ``db`` (n, k)."""
    ab = np.vdot(a, b)
    aa = np.vdot(a, a).real
    bb = float(b @ b)
    m = abs(ab) ** 2 / (aa * bb)
    d_ab = np.conj(a) @ db  # (k,)
    return 2.0 * np.real(np.conj(ab) * d_ab) / (aa * bb) - m * 2.0 * (b @ db) / bb
