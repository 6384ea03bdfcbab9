"""Least-squares frequency-domain (LSFD) mode shapes, residuals and scaling.

With the poles fixed, every FRF is linear in its residues.  The model of FRF
``H_oi`` of kind ``k`` (``k`` = 0 receptance, 1 mobility, 2 accelerance, the
power of ``j w``) is::

    H_oi(w) = (j w)^k [ sum_m ( R_oim / (j w - l_m) + conj(R_oim) / (j w - conj(l_m)) )
                        + UR_oi + LR_oi / (j w)^2 ]

``R`` are displacement (receptance) residues whatever the kind, ``UR`` the
upper residual (flexibility of the modes above the band: constant in
receptance, ``j w UR`` in mobility, ``-w^2 UR`` in accelerance) and ``LR`` the
lower residual (inertia of the modes below the band: ``-LR / w^2`` in
receptance, ``LR / (j w)`` in mobility, constant in accelerance).  The basis is
the same for every FRF, so all FRFs are solved at once: one real QR
factorisation, one triangular solve with every FRF as a right-hand side.

Mode shapes: the residue matrix of each mode ``R_m`` (n_o x n_i) is split into
``psi l^T`` by its dominant singular triplet.  Where a response DOF equals a
reference DOF (a driving point) the shape is scaled to unit modal A,
``R_pq = psi_p psi_q`` (``ModeSet.scaling = "unit_modal_mass"``), and the real
normal-mode approximation ``phi = Re(e^{-j a} psi sqrt(2 j w_d))`` is mass
normalised (exact for proportional damping, where ``psi = phi / sqrt(2 j w_d)``).
Without a driving point the shapes are unit-norm ("arbitrary").
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla

from ..errors import EmacorrWarning, ParameterError
from ..frf import FRF_KINDS, FRFSet
from ..modes import ModeSet
from .plscf import _check_data

__all__ = ["LSFDResult", "driving_points", "lsfd", "synthesize"]


@dataclass(frozen=True, eq=False)
class LSFDResult:
    """Modes and residual terms of an LSFD fit.

    ``modes``: complex shapes (unit modal A where a driving point exists);
    ``normal_modes``: the real approximation (unit modal mass where scaled);
    ``residues`` (n_o, n_i, n_m) complex displacement residues; ``upper`` and
    ``lower`` (n_o, n_i) real residual coefficients (model above);
    ``kind`` the FRF kind; ``driving_point`` the label used for scaling or "".
    """

    modes: ModeSet
    normal_modes: ModeSet
    residues: np.ndarray
    upper: np.ndarray
    lower: np.ndarray
    kind: str
    f_lo_hz: float
    f_hi_hz: float
    driving_point: str = ""

    def synthesize(self, frequency_hz: np.ndarray) -> np.ndarray:
        """(n_o, n_i, n_f) FRFs of the fitted model (modes plus residuals)."""
        return synthesize(frequency_hz, self.modes.poles, self.residues, self.upper, self.lower, self.kind)


def driving_points(frf: FRFSet) -> list[tuple[int, int]]:
    """(response index, reference index) pairs where the response DOF equals the reference DOF.

    Node 0 is no node (UFF node labels are positive; files without DOF information write 0 in
    both fields): a "0:S" response and a "0:S" reference are not a driving point.
    """
    idx = frf.responses.index_of(frf.references, missing="ignore")
    # a response with the opposite sign of the reference is still a driving point: signs are applied
    return [(int(o), i) for i, o in enumerate(idx) if o >= 0 and int(frf.references.node[i]) > 0]


def _basis_complex(w: np.ndarray, poles: np.ndarray, k: int, residuals: bool) -> np.ndarray:
    """Complex design matrix (n_f, 2 n_m [+ 2]) for the real unknowns [Re R, Im R, UR, LR]; the lower
    residual's column is zero at 0 Hz (where its basis function is undefined)."""
    jw = 1j * w
    g = 1.0 / (jw[:, None] - poles[None, :])
    gc = 1.0 / (jw[:, None] - np.conj(poles)[None, :])
    cols = [g + gc, 1j * (g - gc)]
    if residuals:
        with np.errstate(divide="ignore", invalid="ignore"):
            low = np.where(w > 0, 1.0 / np.where(w > 0, jw, 1.0) ** 2, 0.0)
        cols += [np.ones((len(w), 1)), low[:, None]]
    return np.hstack(cols) * (jw**k)[:, None]


def _basis(w: np.ndarray, poles: np.ndarray, k: int, residuals: bool) -> np.ndarray:
    """Real design matrix (2 n_f, 2 n_m [+ 2]) for real unknowns [Re R, Im R, UR, LR]."""
    A = _basis_complex(w, poles, k, residuals)
    return np.vstack([A.real, A.imag])


def synthesize(frequency_hz, poles, residues, upper, lower, kind: str) -> np.ndarray:
    """FRFs (n_o, n_i, n_f) of the modal model with residual terms (see module doc).

    One real matrix product: the real unknowns [Re R, Im R, UR, LR] of every FRF times the complex
    basis (:func:`_basis_complex`, read as interleaved real and imaginary parts); the lower
    residual is left out at 0 Hz.
    """
    w = 2 * np.pi * np.asarray(frequency_hz, dtype=float).reshape(-1)
    k = FRF_KINDS[kind]
    poles = np.asarray(poles, dtype=complex).reshape(-1)
    R = np.asarray(residues)
    n_o, n_i, n_m = R.shape
    n_frf = n_o * n_i
    R2 = R.reshape(n_frf, n_m)
    X = np.empty((n_frf, 2 * n_m + 2))
    X[:, :n_m] = R2.real
    X[:, n_m : 2 * n_m] = R2.imag
    X[:, 2 * n_m] = np.asarray(upper, dtype=float).reshape(n_frf)
    X[:, 2 * n_m + 1] = np.asarray(lower, dtype=float).reshape(n_frf)
    B = np.ascontiguousarray(_basis_complex(w, poles, k, residuals=True).T).view(float)  # (2 n_m + 2, 2 n_f)
    from .._blas import blas_threads

    with blas_threads(1):  # a small product: BLAS threads only contend
        h = X @ B
    return h.view(complex).reshape(n_o, n_i, len(w))


def lsfd(
    frf: FRFSet,
    poles: np.ndarray,
    *,
    f_lo_hz: float | None = None,
    f_hi_hz: float | None = None,
    residuals: bool = True,
    source: str = "test",
    coherence_weights: bool = False,
) -> LSFDResult:
    """Residues, residual terms, complex and real mode shapes for fixed poles.

    Parameters
    ----------
    frf : the measured FRFs.
    poles : (n_m,) complex poles in rad/s (either half plane; the upper one is used).
    f_lo_hz, f_hi_hz : the band fitted (default all lines); 0 Hz is left out.
    residuals : fit the upper and lower residual terms (default True).
    source : text stored in the ModeSets.
    coherence_weights : weight each line by the square root of the mean coherence of the FRFs
        (when they carry coherence): lines the excitation did not reach count less.

    The residues are free per FRF (the pLSCF participation vectors are not
    imposed); the participation factors come from the rank-1 split of each
    mode's residue matrix.
    """
    p = np.asarray(poles, dtype=complex).reshape(-1)
    if p.size == 0:
        raise ParameterError("lsfd poles: expected at least one pole, found none")
    if not np.all(np.isfinite(p)):
        raise ParameterError("lsfd poles: contain NaN or inf")
    p = np.where(p.imag < 0, np.conj(p), p)
    lo = float(frf.frequency_hz[0]) if f_lo_hz is None else float(f_lo_hz)
    hi = float(frf.frequency_hz[-1]) if f_hi_hz is None else float(f_hi_hz)
    lines = frf.band_lines(max(lo, np.nextafter(0.0, 1.0)), hi)
    data = np.asarray(frf.data)[..., lines]  # a view of the band (no FRFSet copy)
    _check_data(data, frf.name or "FRF set", frf)
    k = FRF_KINDS[frf.kind]
    f_band = frf.frequency_hz[lines]
    w = 2 * np.pi * f_band
    n_o, n_i, n_f = data.shape
    n_m = p.size
    n_unk = 2 * n_m + (2 if residuals else 0)
    if 2 * n_f < n_unk + 1:
        raise ParameterError(
            f"lsfd: {n_f} lines in {lo:g}..{hi:g} Hz are too few for {n_m} modes"
            f"{' and residuals' if residuals else ''} ({n_unk} real unknowns per FRF)"
        )
    A = _basis(w, p, k, residuals)  # rows: real parts of the lines, then imaginary parts
    wt2 = None
    if coherence_weights and frf.coherence is not None:
        wt = np.sqrt(np.clip(np.mean(frf.coherence[..., lines], axis=(0, 1)), 0.0, 1.0))
        wt2 = np.concatenate([wt, wt])[:, None]
        A = A * wt2
    cscale = np.linalg.norm(A, axis=0)
    cscale = np.where(cscale > 0, cscale, 1.0)
    A = A / cscale
    from .._blas import blas_threads

    with blas_threads(1):  # a tall thin QR: BLAS threads only contend
        Q, Rr = np.linalg.qr(A, mode="reduced")
        # Q^T (W B) with B = [Re H; Im H] (lines x FRFs), as (H_interleaved Q_interleaved)^T: the FRF
        # rows read in place as interleaved real and imaginary parts (no transposed copy of the data)
        Qw = Q if wt2 is None else Q * wt2
        Qi = np.empty_like(Qw)
        Qi[0::2], Qi[1::2] = Qw[:n_f], Qw[n_f:]
        QtB = (_interleaved_rows(data.reshape(n_o * n_i, n_f)) @ Qi).T
    cond = np.abs(np.diag(Rr))
    if cond.min() < 1e-13 * cond.max():
        warnings.warn(
            f"lsfd: the modal basis is nearly singular in {lo:g}..{hi:g} Hz (two poles almost equal "
            f"or a residual indistinguishable from a mode); results may be unreliable",
            EmacorrWarning,
            stacklevel=2,
        )
    X = sla.solve_triangular(Rr, QtB, check_finite=False) / cscale[:, None]  # (n_unk, n_frf)
    Rres = (X[:n_m] + 1j * X[n_m : 2 * n_m]).T.reshape(n_o, n_i, n_m)
    if residuals:
        upper = X[2 * n_m].reshape(n_o, n_i)
        lower = X[2 * n_m + 1].reshape(n_o, n_i)
    else:
        upper = np.zeros((n_o, n_i))
        lower = np.zeros((n_o, n_i))
    psi, part, scaling, dp_label = _shapes_from_residues(Rres, frf)
    wd = p.imag
    modes = ModeSet.from_poles(p, psi, frf.responses, scaling=scaling, participation=part, source=source)
    phi = _normal_from_complex(psi, wd, dp=None if not dp_label else _dp_index(frf, dp_label))
    normal = ModeSet.from_poles(p, phi, frf.responses, scaling=scaling, participation=part, source=source)
    return LSFDResult(
        modes=modes,
        normal_modes=normal,
        residues=Rres,
        upper=upper,
        lower=lower,
        kind=frf.kind,
        f_lo_hz=float(f_band[0]),
        f_hi_hz=float(f_band[-1]),
        driving_point=dp_label,
    )


def _interleaved_rows(h: np.ndarray) -> np.ndarray:
    """(n, 2 m) real view of complex (n, m) rows, Re and Im interleaved (a copy only when a row is
    not contiguous)."""
    if h.strides[-1] != h.itemsize:
        h = np.ascontiguousarray(h)
    return h.view(h.real.dtype)


def _dp_index(band: FRFSet, label: str) -> int:
    return int(band.responses.labels().index(label))


def _shapes_from_residues(R: np.ndarray, band: FRFSet):
    """psi (n_o, n_m), participation (n_i, n_m), scaling, driving-point label."""
    _n_o, n_i, n_m = R.shape
    Rm = np.transpose(R, (2, 0, 1))  # (n_m, n_o, n_i)
    if n_i == 1:
        psi = Rm[:, :, 0].T.copy()
        part = np.ones((1, n_m), complex)
    else:
        U, s, Vh = np.linalg.svd(Rm, full_matrices=False)
        psi = (U[:, :, 0] * s[:, :1]).T  # (n_o, n_m)
        part = Vh[:, 0, :].T  # (n_i, n_m): R ~ psi l^T with l = Vh[0]
    dps = driving_points(band)
    if dps:
        # per mode the driving point with the largest residue
        rdd = np.stack([R[o, i, :] * band.responses.sign[o] * band.references.sign[i] for o, i in dps])  # (n_dp, n_m)
        best = np.argmax(np.abs(rdd), axis=0)
        o_d = np.array([dps[b][0] for b in best])
        i_d = np.array([dps[b][1] for b in best])
        r_dd = rdd[best, np.arange(n_m)]
        if np.any(np.abs(r_dd) == 0):
            raise ParameterError("lsfd: a driving-point residue is zero; cannot scale to unit modal mass")
        psi_d = np.sqrt(r_dd)
        # psi_p = R_p,i_d / psi_d  (sign of the reference DOF label applied)
        sref = band.references.sign[i_d]
        psi = R[:, i_d, np.arange(n_m)] * sref[None, :] / psi_d[None, :]
        # participation: R_pq = psi_p l_q, least squares over p
        num = np.einsum("om,oim->im", np.conj(psi), R)
        part = num / np.sum(np.abs(psi) ** 2, axis=0)[None, :]
        labels = band.responses.labels()
        used = sorted({labels[o] for o in o_d})
        return psi, part, "unit_modal_mass", used[0]
    # arbitrary scaling: unit norm, largest component real positive
    big = np.argmax(np.abs(psi), axis=0)
    ph = psi[big, np.arange(n_m)]
    ph = ph / np.abs(np.where(ph == 0, 1, ph))
    nrm = np.linalg.norm(psi, axis=0)
    psi_n = psi / (ph * np.where(nrm > 0, nrm, 1))[None, :]
    part = part * (ph * np.where(nrm > 0, nrm, 1))[None, :]
    return psi_n, part, "arbitrary", ""


def _normal_from_complex(psi: np.ndarray, wd: np.ndarray, dp: int | None) -> np.ndarray:
    """Real normal-mode approximation; mass-normalised when psi is unit modal A."""
    c = psi * np.sqrt(2j * wd)[None, :] if dp is not None else psi
    ang = 0.5 * np.angle(np.sum(c * c, axis=0))
    phi = np.real(c * np.exp(-1j * ang)[None, :])
    if dp is not None:
        sgn = np.sign(phi[dp, :])
    else:
        sgn = np.sign(phi[np.argmax(np.abs(phi), axis=0), np.arange(phi.shape[1])])
    return phi * np.where(sgn == 0, 1, sgn)[None, :]
