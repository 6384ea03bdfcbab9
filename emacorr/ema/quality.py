"""Mode quality indicators: MPC, MPD, MCF, autoMAC, reconstruction error.

For a complex shape ``psi`` with ``S_xx = Re^T Re``, ``S_yy = Im^T Im``,
``S_xy = Re^T Im`` and ``e_1 >= e_2`` the eigenvalues of ``[[S_xx, S_xy], [S_xy, S_yy]]``:

* MPC (modal phase collinearity, Pappa et al. 1993) ``= ((e_1 - e_2) / (e_1 + e_2))^2``:
  1 for a real (monophase) mode, 0 for a fully complex one.
* MCF (modal complexity factor) ``= 1 - |psi^T psi|^2 / (psi^H psi)^2`` which equals
  ``1 - MPC``: 0 for a real mode.
* MPD (mean phase deviation, degrees): the |psi|-weighted mean angle between each
  component and the best-fit line through the shape in the complex plane
  (principal direction of ``[Re, Im]``), in 0..90 deg; 0 for a real mode.
"""

from __future__ import annotations

import numpy as np

from ..errors import DimensionError
from ..frf import FRFSet

__all__ = ["ReconstructionError", "auto_mac", "mac", "mcf", "mpc", "mpd", "reconstruction_error"]

from dataclasses import dataclass


def _s(psi: np.ndarray):
    psi = np.asarray(psi)
    if psi.ndim == 1:
        psi = psi[:, None]
    re, im = psi.real, psi.imag
    return np.sum(re * re, axis=0), np.sum(im * im, axis=0), np.sum(re * im, axis=0)


def mpc(shapes: np.ndarray) -> np.ndarray:
    """(n_m,) modal phase collinearity of the columns of ``shapes`` (n_dof, n_m)."""
    sxx, syy, sxy = _s(shapes)
    tot = sxx + syy
    diff = np.sqrt((sxx - syy) ** 2 + 4 * sxy**2)
    return np.where(tot > 0, (diff / np.where(tot > 0, tot, 1)) ** 2, 0.0)


def mcf(shapes: np.ndarray) -> np.ndarray:
    """(n_m,) modal complexity factor ``1 - |psi^T psi|^2 / (psi^H psi)^2``."""
    psi = np.asarray(shapes)
    if psi.ndim == 1:
        psi = psi[:, None]
    num = np.abs(np.sum(psi * psi, axis=0)) ** 2
    den = np.sum(np.abs(psi) ** 2, axis=0) ** 2
    # |psi^T psi| <= psi^H psi: clip the round-off (-1e-16 printed as "MCF -0.000")
    return np.clip(np.where(den > 0, 1 - num / np.where(den > 0, den, 1), 0.0), 0.0, 1.0)


def mpd(shapes: np.ndarray) -> np.ndarray:
    """(n_m,) mean phase deviation in degrees from the best straight line."""
    psi = np.asarray(shapes)
    if psi.ndim == 1:
        psi = psi[:, None]
    sxx, syy, sxy = _s(psi)
    # principal direction of the points (Re, Im): angle maximising the projected energy
    alpha = 0.5 * np.arctan2(2 * sxy, sxx - syy)
    rot = psi * np.exp(-1j * alpha)[None, :]
    mag = np.abs(rot)
    dev = np.arctan2(np.abs(rot.imag), np.abs(rot.real))  # 0..pi/2 off the line
    w = mag.sum(axis=0)
    return np.degrees(np.where(w > 0, np.sum(mag * dev, axis=0) / np.where(w > 0, w, 1), 0.0))


def mac(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """(n_a, n_b) modal assurance criterion between the columns of two shape matrices."""
    a = np.asarray(a)
    b = np.asarray(b)
    if a.ndim == 1:
        a = a[:, None]
    if b.ndim == 1:
        b = b[:, None]
    if a.shape[0] != b.shape[0]:
        raise DimensionError(f"mac: shapes have {a.shape[0]} and {b.shape[0]} rows; expected equal")
    num = np.abs(np.conj(a).T @ b) ** 2
    den = np.outer(np.sum(np.abs(a) ** 2, axis=0), np.sum(np.abs(b) ** 2, axis=0))
    return np.where(den > 0, num / np.where(den > 0, den, 1), 0.0)


def auto_mac(shapes: np.ndarray) -> np.ndarray:
    """(n_m, n_m) MAC of a shape set with itself."""
    return mac(shapes, shapes)


@dataclass(frozen=True, eq=False)
class ReconstructionError:
    """Relative FRF reconstruction error ``||H - H_syn|| / ||H||`` (2-norm over the band).

    ``per_frf`` (n_o, n_i); ``overall`` over all FRFs and lines (Frobenius).
    """

    per_frf: np.ndarray
    overall: float


def reconstruction_error(measured: FRFSet, synthesised: np.ndarray) -> ReconstructionError:
    """Relative error of synthesised FRFs (same shape as ``measured.data``)."""
    h = np.asarray(measured.data)
    s = np.asarray(synthesised)
    if s.shape != h.shape:
        raise DimensionError(f"reconstruction_error: synthesised shape {s.shape}, measured {h.shape}")
    num2, den2 = _sq_norms_of_difference(h, s), _sq_norms(h)
    num, den = np.sqrt(num2), np.sqrt(den2)
    per = np.where(den > 0, num / np.where(den > 0, den, 1), 0.0)
    tot = float(np.sqrt(np.sum(num2)) / max(np.sqrt(np.sum(den2)), np.finfo(float).tiny))
    return ReconstructionError(per_frf=per, overall=tot)


def _sq_norms(x: np.ndarray) -> np.ndarray:
    """Sum over the last axis of |x|^2, as the dot product of the real and imaginary parts with
    themselves (one pass, no temporary array)."""
    x = np.ascontiguousarray(x)
    if np.iscomplexobj(x):
        x = x.view(x.real.dtype)
    return np.einsum("...k,...k->...", x, x)


def _sq_norms_of_difference(h: np.ndarray, s: np.ndarray, rows: int = 16) -> np.ndarray:
    """:func:`_sq_norms` of ``h - s``, a few rows at a time (a small temporary that stays in cache,
    instead of one the size of the data)."""
    hf = h.reshape(-1, h.shape[-1])
    sf = s.reshape(-1, s.shape[-1])
    out = np.empty(len(hf))
    for a in range(0, len(hf), rows):
        out[a : a + rows] = _sq_norms(hf[a : a + rows] - sf[a : a + rows])
    return out.reshape(h.shape[:-1])
