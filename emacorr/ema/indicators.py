"""Mode indicator functions.

* CMIF (complex mode indicator function, Shih et al. 1988): the singular values
  of the FRF matrix ``H(w)`` (n_o x n_i) at every line, largest first; peaks of
  the first curve mark modes, a second curve peaking at the same frequency marks
  a repeated / closely spaced mode.
* MIF (real mode indicator function, after Williams, Crowley and Vold 1985),
  one curve per reference: ``MIF_i(w) = sum_o Re(H_oi)^2 / sum_o |H_oi|^2``.  At
  a lightly damped normal mode the receptance (and accelerance) response is in
  quadrature with the force, its real part vanishes and MIF dips towards 0; for
  mobility the imaginary part is used instead.  Minima mark modes.
"""

from __future__ import annotations

import numpy as np

from ..frf import FRFSet

__all__ = ["cmif", "mif"]


def cmif(frf: FRFSet) -> np.ndarray:
    """(min(n_o, n_i), n_f) singular values of H at each line, largest first (FRF units)."""
    d = np.asarray(frf.data)
    if d.shape[1] == 1:  # the norm over the outputs per line: real and imaginary parts squared and summed
        n_o, _, n_f = d.shape
        x = np.ascontiguousarray(d).view(float).reshape(n_o, 2 * n_f)
        return np.sqrt(np.einsum("ok,ok->k", x, x).reshape(n_f, 2).sum(axis=1))[None, :]
    h = np.transpose(d, (2, 0, 1))  # (n_f, n_o, n_i)
    # the singular values of H are the sqrt of the eigenvalues of H^H H (n_i x n_i): cheap for few references
    g = np.einsum("foi,foj->fij", np.conj(h), h)
    ev = np.linalg.eigvalsh(g)[:, ::-1]
    return np.sqrt(np.clip(ev, 0, None)).T


def mif(frf: FRFSet) -> np.ndarray:
    """(n_i, n_f) real mode indicator function per reference; minima (towards 0) mark modes."""
    h = np.asarray(frf.data)
    part = h.imag if frf.kind == "mobility" else h.real
    num = np.sum(part**2, axis=0)
    den = np.sum(np.abs(h) ** 2, axis=0)
    return np.where(den > 0, num / np.where(den > 0, den, 1), 1.0)
