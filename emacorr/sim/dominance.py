"""Which casing modes the sensor lines rest on: modal contributions, truncation error of any mode
subset, and the smallest subset within X dB of the converged reference (issue #13 item 2).

**One reference sweep, then algebra.**  The rig is swept once with the converged reference casing
(``modes``: FE modes up to the automatic band, plus their static residual flexibility).  Besides the
real sensors the sweep records one virtual sensor per casing mode, its modal acceleration
``q_r''`` (the physical system's row of that modal coordinate), so at every speed and mesh
harmonic k (``w = k z Omega``) the sensor phasor splits exactly into

    a_s = sum_r phi_sr A_r + R_s          A_r = phasor of q_r'',  R_s = the residual coordinates' part.

Each casing mode obeys ``q_r'' + 2 zeta_r w_r q_r' + w_r^2 q_r = F_r`` with ``F_r = phi_b,r^T F``
the modal projection of the bearing forces, so ``A_r = -w^2 F_r / D_r``, ``D_r = w_r^2 - w^2 + 2j
zeta_r w_r w``.  A mode **left out** of a subset S keeps, through the residual flexibility that
the FE stiffness supplies for every mode not retained (:mod:`emacorr.sim.casing_residual`),
exactly its static part ``-w^2 phi_sr F_r / w_r^2 = phi_sr A_r D_r / w_r^2``.  With the bearing
forces held at the reference's (the prediction's one approximation), the lines of S are

    a_s(S) = R_s + sum_{r in S} phi_sr A_r + sum_{r not in S} phi_sr A_r D_r / w_r^2

(``residual=False``: the modes of S only).  That is a forced-response (modal contribution) analysis
of the casing under the simulated bearing forces: far cheaper than one transient sweep per
candidate set, and exact for S = all reference modes.  It neglects how the casing basis changes the
bearing forces themselves (the casing's feedback on the rotor); :func:`casing_order_amplitudes`
runs the coupled sweep for a chosen set, and docs/data/select_truncation.md compares the two for
the bundled study's sets.

**Dominance** of mode r: the largest change, in dB, of any sensor line (orders, speeds, lines above
``floor_db`` of that line's maximum) when r alone is left out of the reference.  **Selection**
(:func:`smallest_set`): greedy forward selection (each step adds the mode that lowers the largest
truncation error most), then backward elimination (drop any mode whose removal keeps the error
within X dB) -- a small set, not a proven minimum (the exact minimum is a subset search).
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from .. import _validate as v
from ..errors import ParameterError
from .model import DEFAULT_ROTOR_CUTOFF_HZ
from .orders import OrderAmplitudes

__all__ = ["ModalContributions", "SetReport", "config_contributions", "dominance", "dominance_db", "explain", "modal_contributions", "set_report",
           "smallest_set"]


def _phasor(x: np.ndarray, n_revolutions: int, order: float) -> np.ndarray:
    """Complex 0-pk phasor (``x = Re[X e^{j w t}]``) of shaft order ``order`` along the last axis."""
    kk = order * n_revolutions
    k = int(round(kk))
    n = x.shape[-1]
    if abs(kk - k) > 1e-9 or not 0 < k < n // 2:
        raise ParameterError(f"modal contributions: order {order:g} x {n_revolutions} revolutions is not a DFT bin "
                             "below Nyquist")
    return 2.0 * (x @ np.exp(-2j * np.pi * k * np.arange(n) / n)) / n


@dataclass(frozen=True, eq=False)
class ModalContributions:
    """The reference sweep split by casing mode (module docstring).

    ``modal_acc[o, i, r]`` phasor of ``q_r''`` at harmonic ``orders[o]`` and speed ``speeds_rpm[i]``;
    ``total[o, i, s]`` the reference sensor phasors; ``sensor_shapes`` (n_s, n_c) = ``phi_sr``;
    ``fe_mode`` (n_c,) 1-based FE mode numbers of the reference casing modes.
    """

    speeds_rpm: np.ndarray
    sensor_names: tuple[str, ...]
    orders: tuple[int, ...]
    mesh_order: float
    fe_mode: np.ndarray
    frequency_hz: np.ndarray
    damping_ratio: np.ndarray
    sensor_shapes: np.ndarray
    modal_acc: np.ndarray
    total: np.ndarray
    residual: bool
    source: str = ""
    modes: object = None   # the reference casing's ModeSet (FE DOFs), when known
    linear: object = None  # _Coupled: the linear coupled model with the reference's mesh excitation

    def __post_init__(self) -> None:
        for k in ("speeds_rpm", "frequency_hz", "damping_ratio", "sensor_shapes"):
            object.__setattr__(self, k, v.frozen(np.asarray(getattr(self, k), float)))
        object.__setattr__(self, "fe_mode", v.frozen(np.asarray(self.fe_mode, np.int64)))
        for k in ("modal_acc", "total"):
            object.__setattr__(self, k, v.frozen(np.asarray(getattr(self, k), complex)))

    @property
    def n_modes(self) -> int:
        return len(self.frequency_hz)

    def _w(self) -> np.ndarray:
        """(n_o, n_v) excitation circular frequency of each line."""
        return 2 * np.pi * np.asarray(self.orders, float)[:, None] * self.mesh_order * self.speeds_rpm[None, :] / 60.0

    def contributions(self) -> np.ndarray:
        """(n_o, n_v, n_s, n_c) ``phi_sr A_r``: each mode's share of each sensor phasor."""
        return self.modal_acc[:, :, None, :] * self.sensor_shapes[None, None, :, :]

    def static_factor(self) -> np.ndarray:
        """(n_o, n_v, n_c) ``D_r / w_r^2``: the part of a mode's contribution that stays (as residual
        flexibility) when it is left out; 0 without residual flexibility."""
        if not self.residual:
            return np.zeros(self.modal_acc.shape)
        w = self._w()[:, :, None]
        wr = 2 * np.pi * self.frequency_hz[None, None, :]
        return (wr**2 - w**2 + 2j * self.damping_ratio * wr * w) / wr**2

    def _rest(self) -> np.ndarray:
        """(n_o, n_v, n_s) what the reference's own residual coordinates add (zero without them)."""
        return self.total - self.contributions().sum(axis=-1)

    def mask(self, keep) -> np.ndarray:
        """Boolean (n_c,) of a subset given as indices or booleans."""
        keep = np.asarray(keep)
        if keep.dtype == bool:
            return keep.copy()
        m = np.zeros(self.n_modes, bool)
        m[keep.astype(np.int64)] = True
        return m

    def forces_phasor(self, keep) -> np.ndarray:
        """(n_o, n_v, n_s) sensor phasors of a subset with the bearing forces held at the reference's
        (modal-contribution algebra, no solve: the ranking estimate)."""
        m = self.mask(keep)
        factor = np.where(m[None, None, :], 1.0, self.static_factor())
        rest = self._rest() if self.residual else 0.0
        return rest + np.einsum("ovsc,ovc->ovs", self.contributions(), factor)

    def predict_phasor(self, keep) -> np.ndarray:
        """(n_o, n_v, n_s) predicted sensor phasors of a subset: the linear coupled model under the
        reference's mesh excitation (:class:`_Coupled`), or the fixed-force estimate without one."""
        if self.linear is None:
            return self.forces_phasor(keep)
        return self.linear.phasors(self.mask(keep), residual=self.residual)

    def _amplitudes(self, phasor: np.ndarray, n_modes: int) -> OrderAmplitudes:
        return OrderAmplitudes(self.speeds_rpm, self.sensor_names, self.orders, np.abs(phasor), self.mesh_order,
                               n_modes, 0, self.source)

    def reference(self) -> OrderAmplitudes:
        return self._amplitudes(self.total, self.n_modes)

    def predict(self, keep) -> OrderAmplitudes:
        """Predicted mesh-order lines (0-pk m/s^2) of a subset (module docstring)."""
        keep = np.asarray(keep)
        n = int(keep.sum()) if keep.dtype == bool else len(keep)
        return self._amplitudes(self.predict_phasor(keep), n)

    def index_of(self, fe_modes, *, what: str = "FE mode numbers") -> np.ndarray:
        """0-based positions of the 1-based FE mode numbers ``fe_modes`` in the reference set."""
        pos = {int(m): i for i, m in enumerate(self.fe_mode)}
        bad = [int(m) for m in fe_modes if int(m) not in pos]
        if bad:
            raise ParameterError(f"{what}: {bad} are not modes of the reference casing (FE modes "
                                 f"{int(self.fe_mode.min())}-{int(self.fe_mode.max())})")
        return np.array([pos[int(m)] for m in fe_modes], dtype=np.int64)


def _mask(ref: np.ndarray, floor_db: float) -> np.ndarray:
    """(n_o, n_v, n_s) lines within ``floor_db`` of the largest reference line of their order and sensor."""
    top = ref.max(axis=1, keepdims=True)
    return (ref >= top * 10 ** (floor_db / 20)) & (ref > 0)


def _err_db(amp: np.ndarray, ref: np.ndarray, mask: np.ndarray) -> np.ndarray:
    """|20 log10(amp / ref)| on the masked lines, 0 elsewhere (same shape as ``ref``; amp may lead with
    extra axes)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        e = np.abs(20 * np.log10(np.where(mask, amp, 1.0) / np.where(mask, ref, 1.0)))
    return np.where(mask, np.nan_to_num(e, nan=np.inf, posinf=np.inf), 0.0)


@dataclass(frozen=True)
class SetReport:
    """Truncation error of one subset against the reference: ``error_db[o, s]`` the largest
    |20 log10(a / a_ref)| over the speeds (lines above the floor) at which ``worst_rpm[o, s]``."""

    label: str
    fe_modes: tuple[int, ...]
    orders: tuple[int, ...]
    sensor_names: tuple[str, ...]
    error_db: tuple[tuple[float, ...], ...]
    worst_rpm: tuple[tuple[float, ...], ...]
    floor_db: float

    @property
    def max_error_db(self) -> float:
        return float(max(max(r) for r in self.error_db)) if self.error_db else 0.0

    def to_dict(self) -> dict:
        return {"label": self.label, "fe_modes": list(self.fe_modes), "n_modes": len(self.fe_modes),
                "max_error_db": self.max_error_db, "floor_db": self.floor_db,
                "error_db": {s: {str(k): self.error_db[o][i] for o, k in enumerate(self.orders)}
                             for i, s in enumerate(self.sensor_names)},
                "worst_rpm": {s: {str(k): self.worst_rpm[o][i] for o, k in enumerate(self.orders)}
                              for i, s in enumerate(self.sensor_names)}}

    def rows(self) -> list[dict]:
        """One row per (sensor, order) for a table."""
        return [{"Set": self.label, "Modes": len(self.fe_modes), "Sensor": s, "Order": k,
                 "Truncation error (dB)": round(self.error_db[o][i], 2), "at (rpm)": self.worst_rpm[o][i]}
                for i, s in enumerate(self.sensor_names) for o, k in enumerate(self.orders)]


def set_report(contrib: ModalContributions, keep_idx, label: str, *, floor_db: float = -20.0,
               amplitudes: OrderAmplitudes | None = None) -> SetReport:
    """Truncation error per sensor and order of the subset ``keep_idx`` (0-based positions in the
    reference set); ``amplitudes`` (e.g. a coupled sweep of that set) replaces the prediction."""
    keep_idx = np.asarray(keep_idx, dtype=np.int64)
    ref = np.abs(contrib.total)
    amp = contrib.predict(keep_idx).amplitude_m_s2 if amplitudes is None else amplitudes.amplitude_m_s2
    mask = _mask(ref, floor_db)
    e = _err_db(amp, ref, mask)                       # (n_o, n_v, n_s)
    worst = e.argmax(axis=1)                          # (n_o, n_s)
    emax = e.max(axis=1)
    rpm = contrib.speeds_rpm[worst]
    return SetReport(label, tuple(int(contrib.fe_mode[i]) for i in np.sort(keep_idx)), contrib.orders,
                     contrib.sensor_names, tuple(tuple(float(x) for x in r) for r in emax),
                     tuple(tuple(float(x) for x in r) for r in rpm), float(floor_db))


def dominance(contrib: ModalContributions, *, floor_db: float = -20.0):
    """Per mode, the largest change (dB) of any sensor line when it alone is left out of the reference
    (the coupled prediction; its static part stays as residual flexibility), and where: list of
    ``(db, sensor, order, rpm)``."""
    ref = np.abs(contrib.total)
    mask = _mask(ref, floor_db)
    out = []
    for r in range(contrib.n_modes):
        m = np.ones(contrib.n_modes, bool)
        m[r] = False
        e = _err_db(np.abs(contrib.predict_phasor(m)), ref, mask)
        o, i, s = np.unravel_index(int(np.argmax(e)), e.shape)
        out.append((float(e[o, i, s]), contrib.sensor_names[s], contrib.orders[o], float(contrib.speeds_rpm[i])))
    return out


def dominance_db(contrib: ModalContributions, *, floor_db: float = -20.0) -> np.ndarray:
    """(n_c,) the dB part of :func:`dominance`."""
    return np.array([d[0] for d in dominance(contrib, floor_db=floor_db)])


def explain(contrib: ModalContributions, keep_idx, *, floor_db: float = -20.0, dom=None) -> dict[int, str]:
    """A reason per reference mode (0-based position -> text) for being in or out of ``keep_idx``,
    from its dominance (``dom``: :func:`dominance`, computed when not given)."""
    dom = dominance(contrib, floor_db=floor_db) if dom is None else dom
    keep = set(np.asarray(keep_idx, dtype=np.int64).tolist())
    out = {}
    for r, (db, s, k, rpm) in enumerate(dom):
        where = f"{s} order {k} at {rpm:g} rpm"
        if r in keep:
            out[r] = f"kept: leaving it out alone changes a line by {db:.2f} dB ({where})"
        else:
            out[r] = (f"left out: leaving it out alone changes a line by {db:.2f} dB at most ({where}); its static "
                      "part stays in the residual flexibility" if contrib.residual else
                      f"left out: leaving it out alone changes a line by {db:.2f} dB at most ({where})")
    return out


def smallest_set(contrib: ModalContributions, max_error_db: float, *, floor_db: float = -20.0,
                 candidates=None, required=(), n_try: int = 6) -> tuple[np.ndarray, list[float]]:
    """A small subset (0-based positions, ascending) whose predicted lines stay within ``max_error_db``
    of the reference (module docstring), and the largest error after each forward step.

    Forward: at each step the ``n_try`` candidates that lower the error most under fixed bearing
    forces are evaluated with the coupled prediction and the best is added; backward: each kept mode,
    least dominant first, is dropped if the coupled error stays within bounds.  ``required``
    positions are always kept; ``candidates`` limits the pool (default every reference mode)."""
    if not max_error_db > 0:
        raise ParameterError(f"max_error_db: expected > 0 dB, found {max_error_db}")
    n = contrib.n_modes
    pool = np.arange(n) if candidates is None else np.asarray(candidates, dtype=np.int64)
    req = set(np.asarray(required, dtype=np.int64).tolist())
    ref = np.abs(contrib.total)
    mask = _mask(ref, floor_db)
    c = contrib.contributions()
    gain = c * (1.0 - contrib.static_factor())[:, :, None, :]          # what adding mode r brings (fixed forces)

    def err(m: np.ndarray) -> float:
        return float(_err_db(np.abs(contrib.predict_phasor(m)), ref, mask).max())

    m = np.zeros(n, bool)
    m[list(req)] = True
    history = [err(m)]
    while history[-1] > max_error_db:
        free = np.array([r for r in pool if not m[r]], dtype=np.int64)
        if free.size == 0:
            break
        cur = contrib.forces_phasor(m)
        trial = np.abs(cur[..., None] + gain[..., free])              # (n_o, n_v, n_s, n_free)
        est = _err_db(np.moveaxis(trial, -1, 0), ref[None], mask[None]).reshape(len(free), -1).max(axis=1)
        tries = free[np.argsort(est, kind="stable")[:max(1, n_try)]]
        errs = []
        for r in tries:
            m[r] = True
            errs.append(err(m))
            m[r] = False
        best = int(np.argmin(errs))
        m[tries[best]] = True
        history.append(errs[best])
    if history[-1] <= max_error_db:
        dom = {int(r): float(np.abs(gain[..., r]).max()) for r in np.flatnonzero(m)}
        for r in sorted(dom, key=dom.get):
            if r in req:
                continue
            m[r] = False
            if err(m) > max_error_db:
                m[r] = True
    return np.flatnonzero(m), history


def modal_contributions(spec=None, *, modes=None, housing=None, speeds_rpm=None, orders=(1, 2), options=None,
                        workers: int = 2, residual: bool = True, dask_address=None) -> ModalContributions:
    """Sweep the rig ``spec`` (a :class:`~emacorr.sim.config.RigSpec`, a path or None: the NASA rig)
    with the reference casing ``modes`` (a unit-modal-mass ModeSet of the FE housing, mode r = FE
    mode r + 1; None: the housing solved to the rig's casing band, ``casing_band_hz``) and split the
    sensor lines by casing mode (module docstring).  ``housing`` a HousingConfig replacing the rig's
    ``[casing] housing``; ``options`` a RunOptions (default the rig's ``[run]``)."""
    from ..fe import build_housing, load_config, solve_band
    from .config import RigSpec, build_rig, casing_band_hz, load_rig

    spec = spec if isinstance(spec, RigSpec) else load_rig(spec)
    raw = dict(spec.raw)
    raw["casing"] = dict(raw.get("casing", {}), residual="static" if residual else "none")
    spec = replace(spec, raw=raw)
    speeds = spec.speeds_rpm if speeds_rpm is None else np.asarray(speeds_rpm, float).reshape(-1)
    if modes is None:
        hcfg = housing if housing is not None else load_config(raw["casing"].get("housing") or None)
        modes = solve_band(build_housing(hcfg), 0.0, casing_band_hz(spec, speeds))
    cfg = build_rig(spec, casing_modes=modes, speeds_rpm=speeds, housing=housing)
    if residual and cfg.casing.residual is None:
        raise ParameterError("modal contributions: the reference casing has no residual flexibility (the modes are "
                             "not modes of the housing; see the warning) -- pass residual=False")
    return config_contributions(cfg, speeds, spec.run if options is None else options, orders=orders,
                                rotor_mode_cutoff_hz=spec.rotor_mode_cutoff_hz, workers=workers,
                                dask_address=dask_address, modes=modes)


def config_contributions(cfg, speeds_rpm, options, *, orders=(1, 2), rotor_mode_cutoff_hz=DEFAULT_ROTOR_CUTOFF_HZ,
                         workers: int = 2,
                         dask_address=None, fe_mode=None, modes=None) -> ModalContributions:
    """:func:`modal_contributions` of a ready :class:`~emacorr.sim.model.GearboxConfig` (its casing as
    the reference; residual flexibility if the casing has it).  ``fe_mode``: 1-based FE numbers of
    the casing modes (default 1..n)."""
    from .model import assemble, reduce
    from .sweep import sweep

    cas = cfg.casing
    phys = assemble(cfg)
    n = phys.n
    nr, nc = phys.n_rotor, cas.n_modes
    ns = len(cas.sensor_names)
    # virtual sensors: every physical coordinate (casing modal coordinates nr..nr+nc among them)
    rec = replace(phys, sensor_rows=np.vstack([phys.sensor_rows, np.eye(n)]),
                  sensor_names=tuple(phys.sensor_names) + tuple(f"u{i}" for i in range(n)))
    msys = reduce(rec, rotor_mode_cutoff_hz)
    speeds = np.asarray(speeds_rpm, float).reshape(-1)
    res = sweep(msys, speeds, options, workers=workers, dask_address=dask_address)
    orders = tuple(int(k) for k in orders)
    tot, acc = [], []
    for k in orders:
        ph = np.concatenate([_phasor(g.sensor_acc_m_s2, g.record_revolutions, k * g.mesh_orders[0]) for g in res.groups])
        tot.append(ph[:, :ns])
        acc.append(ph[:, ns:])
    srt = np.argsort(res.speeds_rpm, kind="stable")
    tot, acc = np.stack(tot)[:, srt], np.stack(acc)[:, srt]          # (n_o, n_v, n_s), (n_o, n_v, n)
    rpm = res.speeds_rpm[srt]
    residual = cas.residual is not None
    lin = _Coupled.of(cfg, phys, rpm, orders, float(res.mesh_orders[0]), acc)
    return ModalContributions(rpm, tuple(cas.sensor_names), orders, float(res.mesh_orders[0]),
                              np.arange(1, nc + 1) if fe_mode is None else fe_mode, cas.frequency_hz,
                              cas.damping_ratio, cas.sensor_shapes, acc[..., nr:nr + nc], tot,
                              residual, f"{cas.source}: {nc} modes" + (" + residual" if residual else ""), modes, lin)


@dataclass(frozen=True, eq=False)
class _Coupled:
    """The linear coupled model (mean mesh stiffness) of the reference, and the mesh excitation
    ``E = Z_ref U_ref`` that reproduces the reference's phasors ``U_ref`` at every line.

    ``E`` is what the mesh does beyond its mean stiffness and damping: the transmission-error and
    friction excitation (plus the stiffness modulation acting on the response, a second-order
    term).  It acts on rotor coordinates; its casing rows, the check ``casing_residue``, are what
    the reduced model the sweep integrated (rotor basis with static coordinates, condensed
    residual flexibility) differs by from the physical matrices ``Z`` is built from.  They are
    kept in ``E`` (acting on the casing coordinates, where they are), so that the full set
    reproduces the reference exactly.  A subset S leaves the other casing modes as massless, undamped
    coordinates of stiffness ``w_r^2`` -- exactly their static compliance, which the residual
    flexibility of S holds -- and the bearing dampers act on the modal part of S only, as in
    :func:`emacorr.sim.model.assemble`.

    Solved by a Schur complement on the casing modal coordinates ``c`` (the rest ``a`` -- rotor and
    static coordinates -- does not depend on S): with the mask ``m`` of S,
    ``Z_cc(m) - (C0 + m C1) Z_aa^-1 (B0 + B1 m)`` is an (n_c, n_c) system per line.
    """

    D0: np.ndarray        # (n_o, n_v, n_c, n_c) casing block without the mask-dependent terms
    dmass: np.ndarray     # (n_o, n_v, n_c) what a kept mode adds on the diagonal: -w^2 + j w 2 zeta_r w_r
    Dd: np.ndarray        # (n_o, n_v, n_c, n_c) bearing-damper casing-casing part (scaled by m_r m_r')
    Q: tuple              # Q00, Q01, Q10, Q11 (n_o, n_v, n_c, n_c)
    ce: tuple             # C0 e, C1 e (n_o, n_v, n_c)
    Sc: np.ndarray        # (n_s, n_c) sensor rows on the casing modal coordinates
    Se: np.ndarray        # (n_o, n_v, n_s) sensor rows of a applied to e = Z_aa^-1 E_a
    SP: tuple             # Sa P, Sa P1 (n_o, n_v, n_s, n_c)
    omega: np.ndarray     # (n_o, n_v)
    casing_residue: float  # max |E casing rows| / max |E rotor rows|

    @classmethod
    def of(cls, cfg, phys, rpm, orders, mesh_order, acc):
        from .harmonic import linear_mesh_matrices
        from .model import _casing_to_rotor

        nr, nc, n = phys.n_rotor, cfg.casing.n_modes, phys.n
        Km, Cm = linear_mesh_matrices(phys)
        om = 2 * np.pi * np.asarray(rpm, float) / 60.0
        w = np.asarray(orders, float)[:, None] * mesh_order * om[None, :]
        R = _casing_to_rotor(cfg)
        labels = {lab: i for i, lab in enumerate(phys.rotor_labels)}
        Cd = np.zeros((n, n))
        for b in cfg.bearings:
            D = np.zeros((3, n))
            for a, dof in enumerate(("X", "Y", "Z")):
                D[a, labels[f"{b.shaft}:{b.node}:{dof}"]] = 1.0
            D[:, nr:nr + nc] = -R @ cfg.casing.bore_shapes[b.bore]
            Cd += D.T @ np.asarray(b.damping_n_s_per_m, float) @ D
        zw = 2 * cfg.casing.damping_ratio * 2 * np.pi * cfg.casing.frequency_hz
        c = np.arange(nr, nr + nc)
        ai = np.concatenate([np.arange(nr), np.arange(nr + nc, n)])
        Kt, Ct, G, M = phys.K + Km, phys.C + Cm, phys.G, phys.M
        jw = 1j * w[..., None, None]
        oG = om[None, :, None, None]
        U = -acc / w[..., None] ** 2
        Z = Kt[None, None] - w[..., None, None] ** 2 * M + jw * (Ct + oG * G)
        E = np.einsum("ovij,ovj->ovi", Z, U)
        residue = float(np.abs(E[..., c]).max()) / max(float(np.abs(E[..., :nr]).max()), 1e-300)
        Ea = E[..., ai]
        Ec = E[..., c]   # the residue: kept, so that the full set reproduces the reference exactly
        Cn = Ct - Cd                                   # without the bearing dampers' casing terms ...
        Cn[np.ix_(ai, ai)] += Cd[np.ix_(ai, ai)]       # ... (their rotor-rotor part does not depend on S)
        Cn[c, c] -= zw
        Zaa = Kt[np.ix_(ai, ai)][None, None] - w[..., None, None] ** 2 * M[np.ix_(ai, ai)] + jw * (
            Cn[np.ix_(ai, ai)] + oG * G[np.ix_(ai, ai)])
        B0 = Kt[np.ix_(ai, c)][None, None] + jw * (Cn[np.ix_(ai, c)] + oG * G[np.ix_(ai, c)])
        C0 = Kt[np.ix_(c, ai)][None, None] + jw * (Cn[np.ix_(c, ai)] + oG * G[np.ix_(c, ai)])
        B1 = jw * Cd[np.ix_(ai, c)]
        C1 = jw * Cd[np.ix_(c, ai)]
        D0 = Kt[np.ix_(c, c)][None, None] + jw * (Cn[np.ix_(c, c)] + oG * G[np.ix_(c, c)])
        Dd = jw * Cd[np.ix_(c, c)]
        dmass = -w[..., None] ** 2 + 1j * w[..., None] * zw[None, None, :]
        rhs = np.concatenate([B0, B1, Ea[..., None]], axis=-1)
        X = np.linalg.solve(Zaa, rhs)
        P, P1, e = X[..., :nc], X[..., nc:2 * nc], X[..., 2 * nc]
        Q = (C0 @ P, C0 @ P1, C1 @ P, C1 @ P1)
        ce = (np.einsum("ovij,ovj->ovi", C0, e) - Ec, np.einsum("ovij,ovj->ovi", C1, e))
        Sa = phys.sensor_rows[:, ai]
        return cls(D0, dmass, Dd, Q, ce, phys.sensor_rows[:, c], np.einsum("sj,ovj->ovs", Sa, e),
                   (np.einsum("sj,ovjc->ovsc", Sa, P), np.einsum("sj,ovjc->ovsc", Sa, P1)), w, residue)

    def phasors(self, keep: np.ndarray, residual: bool = True) -> np.ndarray:
        """(n_o, n_v, n_s) sensor acceleration phasors of the subset ``keep`` (boolean (n_c,)).
        ``residual=False``: the modes left out are removed (no static part; a reference without
        residual flexibility)."""
        m = np.asarray(keep, float)
        live = np.flatnonzero(m) if not residual else np.arange(len(m))
        mm = m[live]
        ix = np.ix_(live, live)
        Q00, Q01, Q10, Q11 = (q[..., ix[0], ix[1]] for q in self.Q)
        A = (self.D0[..., ix[0], ix[1]] + self.Dd[..., ix[0], ix[1]] * np.outer(mm, mm)
             - (Q00 + Q01 * mm[None, :] + mm[:, None] * Q10 + mm[:, None] * Q11 * mm[None, :]))
        A[..., np.arange(len(live)), np.arange(len(live))] += self.dmass[..., live] * mm
        b = -(self.ce[0][..., live] + mm * self.ce[1][..., live])
        Uc = np.linalg.solve(A, b[..., None])[..., 0] if len(live) else np.zeros(b.shape, complex)
        Ua_s = self.Se - np.einsum("ovsc,ovc->ovs", self.SP[0][..., live] + self.SP[1][..., live] * mm, Uc)
        disp = np.einsum("sc,ovc->ovs", self.Sc[:, live], Uc) + Ua_s
        return -self.omega[..., None] ** 2 * disp
