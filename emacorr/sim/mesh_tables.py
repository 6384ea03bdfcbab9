"""The contact law on tabulated mesh states, shared by the time integrators.

A :class:`_MeshTab` holds the tooth-pair states of one mesh (stiffness ``k_i``, separation
``e_i``, friction sign and arms) at a set of mesh positions, one row per position:

* the constant-speed integrator (:mod:`emacorr.sim.integrate`) tabulates the positions of
  one system period once (every speed of a batch is at the same position at the same step)
  and indexes the table with the half-step number, ``hidx`` an int: one state for the batch;
* the run-up integrator (:mod:`emacorr.sim.runup`) evaluates the table at the batch's own
  positions at every stage (a ramp is not periodic), one row per ramp, and passes
  ``hidx = slice(None)``: one state per row of the batch.

The contact law is ``F_i = k_i max(delta - e_i, 0)``, ``W = sum F_i + c delta_dot`` (damping
only while a pair touches), ``f_i = mu sign_i F_i`` with the moments of ``gear.mesh_forces``
(the equality with ``gear.mesh_forces`` is a test).  With residual flexibility
(:mod:`emacorr.sim.condense`) the static compliance sits in series with the teeth and the law
becomes an implicit piecewise-linear equation for the compression, solved exactly
(:func:`residual_mesh_forces`).
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

__all__ = ["ResidualLaw", "residual_law", "residual_mesh_forces"]


@dataclass(frozen=True, eq=False)
class _MeshTab:
    linear: bool
    h: np.ndarray
    c: float
    k: object = None       # scalar (linear) or (P, n_pairs)
    e: np.ndarray | None = None
    Mf: np.ndarray | None = None    # (P, n_pairs, 4)
    kpos: np.ndarray | None = None  # (P, n_pairs) bool
    Map: np.ndarray | None = None   # (4, n): generalised-force rows for [-W, F_f, M_d, M_n]
    cres: object = None             # residual flexibility (_with_residual): series compliance per pair
    ck2: np.ndarray | None = None   # (P, n_pairs, 2): c k e, c k
    phi: np.ndarray | None = None
    a0: float = 1.0


def _pair_dot(F: np.ndarray, X: np.ndarray) -> np.ndarray:
    """``sum_i F[b, i] X[i, :]`` with ``X`` one state (n_pairs, k) for the batch, or one per
    row (B, n_pairs, k)."""
    if X.ndim == 2:
        return F @ X
    return np.einsum("bi,bik->bk", F, X)


def _tab_forces(tab: _MeshTab, hidx, d: np.ndarray, dd: np.ndarray):
    """Contact law at tabulated mesh position ``hidx`` for compressions ``d`` (B,), rates ``dd``.

    Returns ``(W, G4)``: the normal force (B,) and, for a tooth mesh, (B, 4) = ``[-W, F_f, M_d, M_n]``
    with the friction force and moments in gear.py's sign convention (None for a linear mesh).
    """
    if tab.linear:
        return tab.k * d + tab.c * dd, None
    gap = d[:, None] - tab.e[hidx]
    F = np.maximum(gap, 0.0)
    F *= tab.k[hidx]
    G4 = _pair_dot(F, tab.Mf[hidx])        # (B, 4): -sum F, F_f, M_d, M_n
    if tab.c:
        # damping only while a pair touches (sum F > 0)
        G4[:, 0] -= (G4[:, 0] < 0.0) * (tab.c * dd)
    return -G4[:, 0], G4


def _with_residual(tab: _MeshTab, gvec: np.ndarray, a0: float) -> _MeshTab:
    """Per row (mesh position) and pair: the series compliance ``c_i = -Mf_i . gvec`` of the static
    coordinates and ``phi_i = a0 e_i + sum_j c_j k_j max(e_i - e_j, 0)`` (the contact breakpoints)."""
    if tab.linear:
        return replace(tab, cres=float(gvec[0]))
    cres = -(tab.Mf @ gvec)                                  # (P, n_pairs)
    ck = cres * tab.k
    gap = np.maximum(tab.e[:, :, None] - tab.e[:, None, :], 0.0)   # e_i - e_j
    phi = a0 * tab.e + np.einsum("pij,pj->pi", gap, ck)
    phi = np.where(tab.k > 0, phi, np.inf)                   # pairs out of the path never touch
    ck2 = np.ascontiguousarray(np.stack([ck * tab.e, np.where(tab.k > 0, ck, 0.0)], axis=2))   # (P, n_pairs, 2)
    return replace(tab, cres=cres, ck2=ck2, phi=np.ascontiguousarray(phi), a0=float(a0))


def _tab_forces_res(tab: _MeshTab, hidx, L: np.ndarray, Ld: np.ndarray, gam: float, km: float, d0: float, cd1):
    """Contact law with the residual compliance in series (condense.py): returns ``(W, D, G4)``,
    ``G4 = [-sum F, F_f, M_d, M_n]`` (B, 4).  ``L`` the compression without the residual part,
    ``Ld`` its rate (mesh damping), ``cd1`` the 1x damping-force term of the harmonic split.

    ``phi(D) = a0 D + sum_i c_i k_i max(D - e_i, 0)`` is increasing, so pair i touches exactly when
    ``phi(e_i) < b``; then ``D = (b + sum_A c_i k_i e_i) / (a0 + sum_A c_i k_i)``."""
    Fd = tab.c * Ld
    base = L + gam * (cd1 - km * d0)
    b = base - gam * Fd
    if tab.linear:
        W = tab.k * b + Fd
        G4 = np.zeros((len(L), 4))
        G4[:, 0] = -tab.k * b
        return W, b, G4
    A = (tab.phi[hidx] < b[:, None]).astype(float)           # pairs in contact (B, n_pairs)
    nd = _pair_dot(A, tab.ck2[hidx])                          # (B, 2): sum c k e, sum c k
    contact = nd[:, 1] > 0
    D = np.where(contact, (b + nd[:, 0]) / (tab.a0 + nd[:, 1]), base / tab.a0)
    F = D[:, None] - tab.e[hidx]
    np.maximum(F, 0.0, out=F)
    F *= tab.k[hidx]
    G4 = _pair_dot(F, tab.Mf[hidx])
    W = Fd * contact
    W -= G4[:, 0]
    return W, D, G4


def _mesh_table(m, s: np.ndarray) -> _MeshTab:
    """The states of mesh coupling ``m`` at mesh positions ``s`` (P,)."""
    from .meshlink import LinearMesh

    law = m.law
    Map = np.stack([m.hf, m.p_friction, m.g_driver, m.g_driven])
    if isinstance(law, LinearMesh):
        return _MeshTab(True, np.asarray(m.hf), float(law.damping_n_s_per_m), float(law.stiffness_n_per_m), Map=Map)
    return _at_positions(_MeshTab(False, np.asarray(m.hf), float(law.damping_n_s_per_m), Map=Map), law, s)


def _at_positions(tab: _MeshTab, law, s: np.ndarray) -> _MeshTab:
    """``tab`` (a tooth mesh) with the pair states of ``law`` at the mesh positions ``s`` (P,)."""
    st = law.table.evaluate(s)
    mu = float(law.table.spec.friction_coefficient)
    k = np.ascontiguousarray(st.k_n_per_m)
    e = np.ascontiguousarray(st.e_m)
    sg = st.friction_sign
    Mf = np.stack([-np.ones_like(k), mu * sg, mu * sg * st.arm_driver_m, -mu * sg * st.arm_driven_m], axis=2)
    return _MeshTab(False, tab.h, tab.c, k, e, np.ascontiguousarray(Mf), k > 0, tab.Map)


@dataclass(frozen=True, eq=False)
class ResidualLaw:
    """The constants of the implicit contact law of a condensed system, per mesh (condense.py)."""

    delta_c: np.ndarray   # (n_m,) constant compression of the static coordinates
    k_mean: np.ndarray    # (n_m,) the mean mesh stiffness each mesh was condensed with
    gam: np.ndarray       # (n_m,) own static compliance rho[j, j, 0]
    a0: np.ndarray        # (n_m,) 1 - gam k_mean
    cross: np.ndarray     # (n_m, n_m, 4) rho[m, m']
    delta0: np.ndarray    # (n_m,) compression offsets of the meshes


def residual_law(R, meshes) -> ResidualLaw:
    """:class:`ResidualLaw` of the :class:`~emacorr.sim.system.ResidualMaps` ``R`` and the system's meshes."""
    nm = len(meshes)
    km = np.asarray(R.k_mean, float)
    gam = np.array([R.delta[j, j, 0] for j in range(nm)])
    return ResidualLaw(np.asarray(R.delta_c, float), km, gam, 1.0 - gam * km, np.asarray(R.delta, float),
                       np.array([m.delta0 for m in meshes]))


def residual_tables(tabs, R, law: ResidualLaw):
    """The mesh tables with the series compliance of the static coordinates (:func:`_with_residual`)."""
    return [_with_residual(tab, R.delta[j, j], law.a0[j]) for j, tab in enumerate(tabs)]


def residual_mesh_forces(law: ResidualLaw, tabs, hidx, L: np.ndarray, Ld: np.ndarray, a: np.ndarray,
                         G4s: np.ndarray, D: np.ndarray, W: np.ndarray, cd1=None, sforce=None, Ls=None,
                         coeffs: np.ndarray | None = None) -> np.ndarray:
    """Mesh forces with residual flexibility: per mesh the implicit contact law
    ``D = L + rho(G4(D))`` solved exactly for its own static compliance, the other meshes'
    contributions from their latest forces (one Gauss-Seidel pass per stage).

    ``L``, ``Ld`` (B, n_m): compressions without the residual part and their rates; ``cd1``
    (B, n_m) the 1x compression rates of the harmonic split and ``sforce`` its remainder forcing
    (None without the split).  ``Ls`` (B, n_m): the part of ``L`` that is the static coordinates'
    response to external loads (the 1x loads, ``ResidualMaps.forcing``; the run-up's inertia load,
    ``ResidualMaps.load_delta``); the mean mesh stiffness the static coordinates were condensed with
    passes it on to the dynamic coordinates (the first generalised force is
    ``k_m (D - delta_0 - h' q) - W``, condense.py).  Adds the generalised mesh forces to ``a`` (B, n)
    and writes the stiffened generalised forces ``G4s`` (B, n_m, 4), the compressions ``D`` and
    normal forces ``W`` (B, n_m) in place.  Returns ``a``.  With ``coeffs`` (B, n_m, 4) given, the
    generalised forces are written there instead (coefficients of the rows ``Map`` of each mesh;
    the exponential integrator projects them itself) and ``a`` is not touched."""
    nm = len(tabs)
    for j, tab in enumerate(tabs):
        Lj = L[:, j]
        c1 = tab.c * cd1[:, j] if cd1 is not None else 0.0
        Lx = Lj
        if nm > 1:
            Lx = Lj + sum(G4s[:, m] @ law.cross[j, m] for m in range(nm) if m != j)
        km, d0 = law.k_mean[j], law.delta0[j]
        Wj, Dj, G4 = _tab_forces_res(tab, hidx, Lx, Ld[:, j], law.gam[j], km, d0, c1)
        g4s = G4s[:, j]
        g4s[...] = G4
        g4s[:, 0] = km * (Dj - d0) + c1 - Wj
        D[:, j] = Dj
        W[:, j] = Wj
        G4[:, 0] = km * (Dj - Lj + law.delta_c[j]) - Wj
        if Ls is not None:
            G4[:, 0] += km * Ls[:, j]
        if sforce is not None:
            G4[:, 0] += sforce[:, j]
        if coeffs is not None:
            coeffs[:, j] = G4
        else:
            a += G4 @ tab.Map
    return a
