"""Synthetic M, C, K systems with known modes: the truth that EMA tests and benchmarks rest on.

:func:`mck_system` builds a lumped system with prescribed undamped natural
frequencies (a random mass-normalised modal matrix, seeded), proportional
damping plus optional discrete dashpots (non-proportional damping, complex
modes).  :func:`mck_frf` computes its FRFs *directly* by solving
``(K - w^2 M + j w C) x = f`` at every line, independent of any modal
expansion; :func:`mck_modes` gives the exact complex modes from the
state-space eigenproblem, scaled to unit modal A (``psi^T (2 lambda M + C) psi = 1``),
so that the receptance is ``sum_r psi_r psi_r^T / (j w - lambda_r) + c.c.``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla

from ..dofs import Dofs
from ..errors import ParameterError
from ..frf import FRF_KINDS, FRFSet
from ..modes import ModeSet

__all__ = ["MCKSystem", "add_complex_noise", "mck_frf", "mck_modes", "mck_system"]


@dataclass(frozen=True, eq=False)
class MCKSystem:
    """Mass (kg), damping (N s/m) and stiffness (N/m) matrices on labelled DOFs."""

    M: np.ndarray
    C: np.ndarray
    K: np.ndarray
    dofs: Dofs

    @property
    def n_dof(self) -> int:
        return self.M.shape[0]


def mck_system(
    natural_frequencies_hz,
    *,
    n_dof: int | None = None,
    damping_ratio: float = 0.01,
    dashpots: int = 0,
    dashpot_ratio: float = 0.5,
    seed: int = 0,
    nodes: np.ndarray | None = None,
) -> MCKSystem:
    """A system whose undamped natural frequencies are exactly ``natural_frequencies_hz``.

    Parameters
    ----------
    natural_frequencies_hz : the n_dof undamped frequencies (or fewer: the
        remaining ones are spread between 8x and 20x the highest given).
    n_dof : number of DOFs (default: len of the frequencies).
    damping_ratio : Rayleigh (mass + stiffness) damping fitted to give this
        ratio at the lowest and highest given frequency.
    dashpots : number of discrete dashpots between random DOF pairs (makes the
        damping non-proportional); each has ``dashpot_ratio`` times the mean
        proportional damping coefficient.
    """
    f = np.asarray(natural_frequencies_hz, dtype=float).reshape(-1)
    if f.size == 0 or np.any(f <= 0):
        raise ParameterError("mck_system natural_frequencies_hz: expected positive frequencies")
    n = int(n_dof or f.size)
    rng = np.random.default_rng(seed)
    if n > f.size:
        extra = np.sort(rng.uniform(8 * f.max(), 20 * f.max(), n - f.size))
        f = np.concatenate([f, extra])
    elif n < f.size:
        raise ParameterError(f"mck_system: {f.size} frequencies for {n} DOFs")
    w = 2 * np.pi * f
    m = rng.uniform(0.5, 1.5, n)
    q, _ = np.linalg.qr(rng.standard_normal((n, n)))
    phi = q / np.sqrt(m)[:, None]  # phi^T M phi = I
    Mphi = m[:, None] * phi
    K = Mphi @ np.diag(w**2) @ Mphi.T
    K = 0.5 * (K + K.T)
    M = np.diag(m)
    given = 2 * np.pi * np.asarray(natural_frequencies_hz, dtype=float).reshape(-1)
    w1, w2 = given.min(), max(given.max(), given.min() * 1.0001)
    # Rayleigh: zeta(w) = a / (2 w) + b w / 2 equal to damping_ratio at w1 and w2
    b = 2 * damping_ratio / (w1 + w2)
    a = b * w1 * w2
    C = a * M + b * K
    if dashpots:
        c0 = float(np.mean(np.diag(C))) * dashpot_ratio
        for _ in range(int(dashpots)):
            i, j = rng.choice(n, 2, replace=False)
            C[i, i] += c0
            C[j, j] += c0
            C[i, j] -= c0
            C[j, i] -= c0
    nodes = np.arange(1, n + 1) if nodes is None else np.asarray(nodes)
    dofs = Dofs(nodes, np.full(n, 3), np.ones(n, int))
    return MCKSystem(M, C, K, dofs)


def mck_frf(
    system: MCKSystem,
    frequency_hz: np.ndarray,
    reference_index,
    *,
    response_index=None,
    kind: str = "receptance",
) -> FRFSet:
    """Exact FRFs by direct solution of the dynamic stiffness at every line."""
    f = np.asarray(frequency_hz, dtype=float)
    w = 2 * np.pi * f
    ref = np.atleast_1d(np.asarray(reference_index, dtype=int))
    rsp = np.arange(system.n_dof) if response_index is None else np.atleast_1d(np.asarray(response_index, int))
    Z = system.K[None] - (w**2)[:, None, None] * system.M[None] + 1j * w[:, None, None] * system.C[None]
    rhs = np.zeros((len(f), system.n_dof, len(ref)), dtype=complex)
    rhs[:, ref, np.arange(len(ref))] = 1.0
    from .._blas import blas_threads

    with blas_threads(1):  # many small solves: BLAS threads only contend
        x = np.linalg.solve(Z, rhs)  # (n_f, n_dof, n_ref)
    h = np.transpose(x[:, rsp, :], (1, 2, 0)) * (1j * w) ** FRF_KINDS[kind]
    return FRFSet(f, h, system.dofs[rsp], system.dofs[ref], kind=kind, name="synthetic MCK")


def mck_modes(system: MCKSystem) -> ModeSet:
    """Exact complex modes (upper-half-plane poles), unit modal A, sorted by frequency."""
    n = system.n_dof
    M, C, K = system.M, system.C, system.K
    A = np.block([[C, M], [M, np.zeros_like(M)]])
    B = np.block([[K, np.zeros_like(K)], [np.zeros_like(K), -M]])
    lam, Y = sla.eig(-B, A)
    up = lam.imag > 0
    lam, Y = lam[up], Y[:, up]
    order = np.argsort(np.abs(lam), kind="stable")
    lam, Y = lam[order], Y[:, order]
    psi = Y[:n]
    a = np.einsum("ir,ir->r", psi, (2 * M) @ psi) * lam + np.einsum("ir,ir->r", psi, C @ psi)
    psi = psi / np.sqrt(a)[None, :]
    return ModeSet.from_poles(lam, psi, system.dofs, scaling="unit_modal_mass", source="synthetic MCK (exact)")


def add_complex_noise(frf: FRFSet, level: float, *, seed: int = 0) -> FRFSet:
    """Add complex Gaussian noise of ``level`` times the RMS magnitude of each FRF.

    ``level = 0.02`` is "2 % complex noise": each line of FRF (o, i) gets
    ``level * rms(|H_oi|) * (n1 + j n2) / sqrt(2)`` with standard normal n1, n2.
    """
    from dataclasses import replace

    rng = np.random.default_rng(seed)
    d = np.asarray(frf.data)
    rms = np.sqrt(np.mean(np.abs(d) ** 2, axis=2, keepdims=True))
    noise = (rng.standard_normal(d.shape) + 1j * rng.standard_normal(d.shape)) / np.sqrt(2)
    return replace(frf, data=d + level * rms * noise, name=f"{frf.name} + {level:g} noise")
