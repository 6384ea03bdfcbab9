"""Simulator configuration files (TOML) -> :class:`RigSpec` -> :class:`GearboxConfig`.

The default is ``emacorr/data/rig_nasa.toml``: the NASA gear-noise rig (Table 1 gears,
71.77 N m, 0.05 mm bow at the driver) in the default FE housing.  Every number is
checked on reading: a NaN/inf anywhere, a missing or unknown key, a wrong type raise a
:class:`ParameterError` naming the file and the key path (``meshes[0].gear.module_m``).

Casing sources (``[casing] source``): ``"fe"`` -- build the FE housing
(:mod:`emacorr.fe`, optional ``housing`` TOML) and take all its modes up to ``f_hi_hz``;
``"synthetic"`` -- :func:`emacorr.sim.casing.synthetic_casing` with ``frequencies_hz``;
``"rigid"`` -- no casing modes; or a file of reduced modes given to :func:`build_rig`
(``--casing-modes``), whose bore and sensor nodes come from the FE housing's numbering
(or ``[casing.bore_nodes]`` and ``node`` in ``[[casing.sensors]]``).
"""

from __future__ import annotations

import math
import tomllib
from contextlib import contextmanager
from dataclasses import dataclass, fields
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

from ..dofs import Dofs
from ..errors import EmacorrError, EmacorrFileError, ParameterError
from .bearings import Bearing
from .casing import CasingModel, casing_from_modes, rigid_casing, synthetic_casing
from .model import DEFAULT_ROTOR_CUTOFF_HZ, Bow, Drive, GearboxConfig, Imbalance, MeshSpec
from .rotor import Disk, Shaft
from .simulate import RunOptions

__all__ = ["BAND_MARGIN", "RigSpec", "build_rig", "casing_band_hz", "default_rig_path", "load_rig", "mesh_orders_of", "parse_speeds"]


def default_rig_path() -> Path:
    return Path(str(resources.files("emacorr") / "data" / "rig_nasa.toml"))


def parse_speeds(text, *, name: str = "speeds_rpm") -> np.ndarray:
    """``"500:6000:250"`` (start:stop:step, stop included; ``"6000:500:250"`` descends), ``"1500,5500"``
    or a list (any order) -> rpm array in the order given.  A sweep of constant speeds does not
    depend on their order (each speed is its own steady state); its results are listed ascending."""
    if isinstance(text, (list, tuple, np.ndarray)):
        vals = np.asarray(text, float)
    else:
        t = str(text).strip()
        try:
            if ":" in t:
                parts = [float(x) for x in t.split(":")]
                if len(parts) != 3:
                    raise ValueError
                a, b, c = parts
                if not (np.isfinite([a, b, c]).all() and c > 0):
                    raise ParameterError(f"{name}: expected start:stop:step with step > 0 (a descending list is "
                                         f"written with stop below start and a positive step, e.g. "
                                         f"'3000:1000:500'), found {t!r}")
                vals = np.arange(a, b + 0.5 * c, c) if b >= a else np.arange(a, b - 0.5 * c, -c)
            else:
                vals = np.array([float(x) for x in t.split(",") if x.strip()])
        except ParameterError:
            raise
        except ValueError:
            raise ParameterError(f"{name}: expected 'start:stop:step' or comma-separated rpm, found {t!r}") from None
    if vals.size == 0:
        raise ParameterError(f"{name}: expected at least one speed, found none")
    if not np.all(np.isfinite(vals)):
        raise ParameterError(f"{name}: expected finite speeds, found {vals.tolist()}")
    if np.any(vals <= 0):
        raise ParameterError(f"{name}: expected speeds > 0 rpm, found {vals[vals <= 0].tolist()}")
    return vals


@dataclass(frozen=True, eq=False)
class RigSpec:
    """A parsed configuration (casing not yet built)."""

    source: str
    raw: dict
    speeds_rpm: np.ndarray
    run: RunOptions
    rotor_mode_cutoff_hz: float | None
    workers: int
    name: str = "rig"


_RUN_KEYS = {"speeds_rpm", "record_revolutions", "max_runin_revolutions", "min_runin_revolutions", "periodic_tolerance",
             "min_steps_per_mesh_cycle", "steps_per_rev", "rotor_mode_cutoff_hz", "rotor_damping_ratio", "workers",
             "initial", "stability_safety", "integrator"}
_TOP = {"name", "run", "casing", "shafts", "bearings", "meshes", "drive", "imbalances", "bows"}


def _scan_finite(obj: Any, path: str, source: str) -> None:
    if isinstance(obj, dict):
        for k, v in obj.items():
            _scan_finite(v, f"{path}.{k}" if path else str(k), source)
    elif isinstance(obj, list):
        for i, v in enumerate(obj):
            _scan_finite(v, f"{path}[{i}]", source)
    elif isinstance(obj, float) and not math.isfinite(obj):
        raise ParameterError(f"{source}: {path}: expected a finite number, found {obj}")


def load_rig(path: str | Path | None = None) -> RigSpec:
    """Read and check a simulator TOML file (None: the default NASA rig)."""
    p = default_rig_path() if path is None else Path(path)
    if not p.is_file():
        raise EmacorrFileError(f"{p}: simulator configuration not found")
    try:
        raw = tomllib.loads(p.read_text(encoding="utf-8"))
    except tomllib.TOMLDecodeError as exc:
        raise ParameterError(f"{p}: not valid TOML: {exc}") from None
    src = str(p)
    _scan_finite(raw, "", src)
    unknown = set(raw) - _TOP
    if unknown:
        raise ParameterError(f"{src}: unknown section(s) {sorted(unknown)}; expected {sorted(_TOP)}")
    run = dict(raw.get("run", {}))
    bad = set(run) - _RUN_KEYS
    if bad:
        raise ParameterError(f"{src}: [run]: unknown key(s) {sorted(bad)}; expected {sorted(_RUN_KEYS)}")
    speeds = parse_speeds(run.get("speeds_rpm", "500:6000:250"), name=f"{src}: run.speeds_rpm")
    kw = {k: run[k] for k in ("record_revolutions", "max_runin_revolutions", "min_runin_revolutions",
                              "periodic_tolerance", "min_steps_per_mesh_cycle", "steps_per_rev", "initial",
                              "stability_safety", "integrator") if k in run}
    try:
        opts = RunOptions(**kw)
    except ParameterError as exc:
        raise ParameterError(f"{src}: run.{exc}") from None
    cut = run.get("rotor_mode_cutoff_hz", DEFAULT_ROTOR_CUTOFF_HZ)
    if cut is not None and not (isinstance(cut, (int, float)) and cut > 0):
        raise ParameterError(f"{src}: run.rotor_mode_cutoff_hz: expected a frequency > 0 Hz, found {cut!r}")
    workers = run.get("workers", 2)
    if not isinstance(workers, int) or workers < 1:
        raise ParameterError(f"{src}: run.workers: expected an integer >= 1, found {workers!r}")
    for sec in ("shafts", "bearings", "meshes", "drive"):
        if sec not in raw:
            raise ParameterError(f"{src}: missing section [{sec}]")
    return RigSpec(src, raw, speeds, opts, None if cut is None else float(cut), workers, str(raw.get("name", p.stem)))


@contextmanager
def _where(where: str):
    """Turn a bare TypeError/ValueError raised while building an object from the TOML table at
    ``where`` (e.g. float('abc') on a string value) into a ParameterError naming the file and key
    path; a ParameterError that does not name the file yet gets the same prefix, other emacorr
    errors pass through unchanged."""
    src = where.split(": ", 1)[0]
    try:
        yield
    except ParameterError as exc:
        if str(exc).startswith(src):
            raise
        raise ParameterError(f"{where}: {exc}") from None
    except EmacorrError:
        raise
    except (TypeError, ValueError) as exc:
        raise ParameterError(f"{where}: {exc}") from None


def _numeric(v) -> bool:
    """A number, or a (nested) list of numbers -- what a float/array field of a TOML table may hold."""
    if isinstance(v, (list, tuple)):
        return all(_numeric(x) for x in v)
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def _take(d: dict, cls, where: str, *, rename: dict | None = None, skip=()):
    types = {f.name: f.type for f in fields(cls)}
    names = set(types)
    rename = rename or {}
    kw = {}
    for k, v in d.items():
        if k in skip:
            continue
        kk = rename.get(k, k)
        if kk not in names:
            raise ParameterError(f"{where}: unknown key {k!r}; expected one of {sorted(names - set(skip))}")
        t = str(types[kk])
        if not (v is None and "None" in t):
            if t.replace(" | None", "") == "int":
                if isinstance(v, bool) or not isinstance(v, int):
                    raise ParameterError(f"{where}.{k}: expected an integer, found {v!r}")
            elif ("float" in t or "ndarray" in t) and not _numeric(v):
                what = "a number" if t.replace(" | None", "") == "float" else "a number or a list of numbers"
                raise ParameterError(f"{where}.{k}: expected {what}, found {v!r}")
        kw[kk] = v
    return kw


def _float(d, key, where, default=None):
    if key not in d:
        if default is None:
            raise ParameterError(f"{where}.{key}: missing")
        return default
    x = d[key]
    if isinstance(x, bool) or not isinstance(x, (int, float)):
        raise ParameterError(f"{where}.{key}: expected a number, found {x!r}")
    return float(x)


def _casing(spec: RigSpec, bores: list[str], casing_modes=None, speeds_rpm=None, casing_geometry=None,
            housing=None) -> CasingModel:
    src = spec.source
    c = dict(spec.raw.get("casing", {"source": "rigid"}))
    kind = c.get("source", "fe")
    sensors = c.get("sensors", [])
    zeta = _float(c, "damping_ratio", f"{src}: casing", 0.01)
    if casing_modes is None and kind == "rigid":
        return rigid_casing(bores)
    if casing_modes is None and kind == "synthetic":
        fr = c.get("frequencies_hz")
        if not fr:
            raise ParameterError(f"{src}: casing.frequencies_hz: expected a list of frequencies for source = 'synthetic'")
        names = [s["name"] for s in sensors] or None
        return synthetic_casing(fr, bores, len(sensors) or 3, damping_ratio=zeta,
                                modal_mass_kg=_float(c, "modal_mass_kg", f"{src}: casing", 5.0),
                                seed=int(c.get("seed", 0)), sensor_names=names)
    if casing_modes is None and kind != "fe":
        raise ParameterError(f"{src}: casing.source: expected 'fe', 'synthetic' or 'rigid', found {kind!r}")
    if casing_modes is not None and c.get("bores"):
        return _casing_from_bore_geometry(spec, c, casing_modes, casing_geometry, zeta)
    # FE housing numbering (bores, sensors) -- built, and solved when no mode file is given
    from ..fe import build_housing, load_config, solve_band

    hpath = c.get("housing") or None
    model = build_housing(housing if housing is not None else load_config(hpath))
    if casing_modes is None:
        f_hi = casing_band_hz(spec, speeds_rpm)
        how = "" if c.get("f_hi_hz", "auto") != "auto" else ' Hz ("auto"; set casing.f_hi_hz to a number in Hz to choose the band)'
        with _where(f"{src}: casing.f_hi_hz = {f_hi:g}{how}"):
            modes = solve_band(model, 0.0, f_hi)
    else:
        modes = casing_modes
    bore_nodes = {b.name: np.asarray(b.node_ids, int) for b in model.bores}
    for k, ids in dict(c.get("bore_nodes", {})).items():
        bore_nodes[k] = np.asarray(ids, int)
    centres = {b.name: np.asarray(b.centre_m, float) for b in model.bores}
    dirs, nodes, names = [], [], []
    for i, s in enumerate(sensors):
        w = f"{src}: casing.sensors[{i}]"
        nm = s.get("name")
        if "node" in s:
            node = int(s["node"])
        elif nm in model.sensors:
            node = int(model.sensors[nm])
        else:
            raise ParameterError(f"{w}: sensor {nm!r} is not a named sensor of the housing {sorted(model.sensors)} "
                                 f"and has no node")
        d = str(s.get("direction", "Z")).upper().lstrip("+")
        if d not in ("X", "Y", "Z"):
            raise ParameterError(f"{w}.direction: expected X, Y or Z, found {s.get('direction')!r}")
        dirs.append(d)
        nodes.append(node)
        names.append(nm or f"{node}:{d}")
    sdofs = Dofs.from_labels([f"{n}:+{d}" for n, d in zip(nodes, dirs)])
    cas = casing_from_modes(modes, bore_nodes, sdofs, names, default_damping_ratio=zeta,
                            shaft_axis=tuple(np.asarray(model.shaft_axis, float)), bore_centres_m=centres)
    kind_r = c.get("residual", "static")
    if kind_r not in ("static", "none"):
        raise ParameterError(f"{src}: casing.residual: expected 'static' or 'none', found {kind_r!r}")
    if kind_r == "static":
        from dataclasses import replace

        from .casing_residual import casing_residual

        try:
            res = casing_residual(model, modes, bore_nodes, sdofs)
        except ParameterError as exc:
            import warnings

            from ..errors import EmacorrWarning

            warnings.warn(f"{src}: casing.residual = 'static': {exc}; the casing runs on its modes only (no residual "
                          "flexibility)", EmacorrWarning, stacklevel=3)
            return cas
        cas = replace(cas, residual=res)
    return cas


def _casing_from_bore_geometry(spec: RigSpec, c: dict, modes, geometry, zeta: float) -> CasingModel:
    """A mode file of any FE model: bores from ``[[casing.bores]]`` (centre, axis, radius) found in
    the file's geometry, sensors by ``node`` and ``direction`` (bores.py)."""
    import warnings

    from ..errors import EmacorrWarning
    from .bores import find_ring_nodes, parse_bores

    src = spec.source
    specs = parse_bores(c["bores"], f"{src}: casing.bores")
    if geometry is None or not len(geometry.node_ids):
        raise ParameterError(f"{src}: casing.bores: the mode file holds no geometry (node coordinates) to find the "
                             "bore rings in; give a file with its nodes (UFF 15/2411, OP2 GEOM, .frd)")
    bore_nodes = {b.name: find_ring_nodes(geometry, b, where=f"{src}: casing.bores") for b in specs}
    axes = np.array([np.asarray(b.axis) / np.linalg.norm(b.axis) for b in specs])
    axes *= np.sign(axes @ axes[0])[:, None]
    if np.any(axes @ axes[0] < 1 - 1e-6):
        raise ParameterError(f"{src}: casing.bores: the bore axes are not parallel (parallel shafts only)")
    dirs, nodes, names = [], [], []
    for i, s in enumerate(c.get("sensors", [])):
        w = f"{src}: casing.sensors[{i}]"
        if "node" not in s:
            raise ParameterError(f"{w}.node: missing (a mode file with [[casing.bores]] has no named sensors)")
        d = str(s.get("direction", "Z")).upper().lstrip("+")
        if d not in ("X", "Y", "Z"):
            raise ParameterError(f"{w}.direction: expected X, Y or Z, found {s.get('direction')!r}")
        dirs.append(d)
        nodes.append(int(s["node"]))
        names.append(s.get("name") or f"{int(s['node'])}:{d}")
    sdofs = Dofs.from_labels([f"{n}:+{d}" for n, d in zip(nodes, dirs)])
    if c.get("residual", "static") == "static":
        warnings.warn(f"{src}: casing.residual = 'static': no stiffness is known for the mode file's model, so the "
                      "casing runs on its modes only (no residual flexibility); keep modes well past the highest "
                      "excited frequency, or set residual = 'none' to silence this", EmacorrWarning, stacklevel=3)
    return casing_from_modes(modes, bore_nodes, sdofs, names, default_damping_ratio=zeta,
                             shaft_axis=tuple(axes.mean(axis=0) / np.linalg.norm(axes.mean(axis=0))),
                             bore_centres_m={b.name: np.asarray(b.centre_m) for b in specs})


def mesh_orders_of(raw: dict) -> list[float]:
    """Mesh cycles per input revolution of every mesh of a parsed TOML (teeth and shaft ratios)."""
    drive = raw.get("drive", {})
    ratio = {str(drive.get("input_shaft")): 1.0}
    meshes = raw.get("meshes", [])
    teeth = []
    for m in meshes:
        g = m.get("gear", {})
        z = m.get("teeth", (28, 28))
        teeth.append((int(g.get("teeth_driver", z[0] if m.get("gear") is None else 28)),
                      int(g.get("teeth_driven", z[1] if m.get("gear") is None else 28))))
    for _ in range(len(meshes) + 1):
        for m, (z1, z2) in zip(meshes, teeth):
            a, b = str(m.get("driver")), str(m.get("driven"))
            if a in ratio and b not in ratio:
                ratio[b] = ratio[a] * z1 / z2
            elif b in ratio and a not in ratio:
                ratio[a] = ratio[b] * z2 / z1
    return [z1 * ratio.get(str(m.get("driver")), 1.0) for m, (z1, _) in zip(meshes, teeth)]


BAND_MARGIN = 1.5
"""Default ``[casing] band_margin`` of the "auto" band (see :func:`casing_band_hz`)."""


def casing_band_hz(spec: RigSpec, speeds_rpm=None) -> float:
    """Upper end of the FE casing band: ``[casing] f_hi_hz`` when a number; ``"auto"`` (the default):
    ``band_margin`` x the highest excited frequency, ``band_harmonics`` (default 2) x the highest
    mesh order x the highest speed / 60 (default margin :data:`BAND_MARGIN` = 1.5: the modes just
    above the band are then at least 1.5 x the highest line, where the residual flexibility
    represents them; 1.25 left the NASA rig's mesh lines up to 21 % off the converged reference,
    tests/sim/test_sim_convergence.py and docs/sim.md "Basis convergence"), and never
    below ``band_min_hz`` (default 3000 Hz, the paper's 0-3 kHz FE set), so a low-speed run keeps the
    housing's first modes.  With "auto" the band follows the highest speed of the list: results at one
    speed then depend on the list only through the casing modes kept (the residual flexibility holds
    the rest; JSON ``casing_band_hz`` says which band was used)."""
    c = spec.raw.get("casing", {})
    where = f"{spec.source}: casing"
    v = c.get("f_hi_hz", "auto")
    if v != "auto":
        return _float(c, "f_hi_hz", where)
    rpm = float(np.max(spec.speeds_rpm if speeds_rpm is None else speeds_rpm))
    k = c.get("band_harmonics", 2)
    if isinstance(k, bool) or not isinstance(k, int) or k < 1:
        raise ParameterError(f"{where}.band_harmonics: expected an integer >= 1, found {k!r}")
    margin = _float(c, "band_margin", where, BAND_MARGIN)
    if not margin >= 1.0:
        raise ParameterError(f"{where}.band_margin: expected >= 1, found {margin:g}")
    floor = _float(c, "band_min_hz", where, 3000.0)
    if not floor > 0.0:
        raise ParameterError(f"{where}.band_min_hz: expected > 0 Hz, found {floor:g}")
    band = float(max(floor, margin * k * max(mesh_orders_of(spec.raw)) * rpm / 60.0))
    if band > MAX_AUTO_BAND_HZ:
        # (outside review: 50000 rpm asked for 58 kHz of FE modes and stalled; 1e9 rpm ended in an
        # ARPACK error naming neither the speeds nor the band)
        raise ParameterError(f"speeds up to {rpm:g} rpm excite mesh harmonics to {band / margin:.0f} Hz: the automatic "
                             f"casing band would need the housing's FE modes to {band:.0f} Hz (more than "
                             f"{MAX_AUTO_BAND_HZ:.0f} Hz: thousands of modes, far beyond what the mesh resolves). "
                             f"Expected lower speeds, or set [casing] f_hi_hz to the band you want solved")
    return band


#: the largest casing band "auto" asks the FE eigen-solver for (a number in [casing] f_hi_hz is taken as given)
MAX_AUTO_BAND_HZ = 20000.0


def _gear_keys(msg: str, i: int) -> str:
    """A GearPairSpec message with the TOML key path instead of the class name."""
    key = f"meshes[{i}].gear"
    return msg.replace("GearPairSpec.", f"{key}.") if "GearPairSpec." in msg else f"{key}: {msg}"


def _check_gear_fit(spec: RigSpec, i: int, m: dict, gear, shafts, from_bores) -> None:
    """The gears of mesh ``i`` at the distance of their shaft centres; an error names the TOML key,
    the centre distance the teeth need and the key that sets the centres."""
    from dataclasses import replace

    from .gear import mesh_geometry, zero_backlash_centre_distance_m

    by = {s.name: s for s in shafts}
    a, b = by.get(str(m.get("driver"))), by.get(str(m.get("driven")))
    if a is None or b is None or gear.center_distance_m is not None:
        return  # unknown shafts are reported by GearboxConfig; a given distance is checked against the centres there
    dist = float(np.hypot(*(np.subtract(b.centre_xy_m, a.centre_xy_m))))
    try:
        mesh_geometry(replace(gear, center_distance_m=dist))
    except ParameterError as exc:
        need = zero_backlash_centre_distance_m(gear)
        where = f"{spec.source}: meshes[{i}].gear"
        msg = (f"{where}: teeth {gear.teeth_driver}/{gear.teeth_driven} of module {gear.module_m * 1e3:g} mm need a "
               f"centre distance of {need * 1e3:.3f} mm (zero backlash), but the centres of shafts {a.name!r} and "
               f"{b.name!r} are {dist * 1e3:.3f} mm apart ({_gear_keys(str(exc), i)}). ")
        if from_bores.get(a.name) or from_bores.get(b.name):
            hp = spec.raw.get("casing", {}).get("housing") or "emacorr/data/housing_nasa.toml"
            msg += (f"The shaft centres come from the housing's bores: set [bores] centre_distance_m = {need:.6g} in a "
                    f"copy of the housing TOML ({hp}) and point [casing] housing at it, or give shafts[].centre_xy_m")
        else:
            msg += f"Set shafts[].centre_xy_m of {a.name!r} and {b.name!r} {need:.6g} m apart"
        raise ParameterError(msg) from None


def build_rig(spec: RigSpec, *, casing_modes=None, casing: CasingModel | None = None, speeds_rpm=None,
              casing_geometry=None, housing=None) -> GearboxConfig:
    """The :class:`GearboxConfig` of a parsed configuration (builds the casing model; ``speeds_rpm``,
    default the file's, sets the automatic casing band; ``casing_geometry`` the nodes of a mode
    file whose bores ``[[casing.bores]]`` gives by centre, axis and radius).

    ``housing`` (a :class:`emacorr.fe.HousingConfig`) replaces the configuration's
    ``casing.housing`` file: the housing whose bores, sensors and node numbers the
    ``casing_modes`` belong to (the study passes the one its FE stage solved).
    """
    src = spec.source
    raw = spec.raw
    bearings_raw = raw["bearings"]
    bores = sorted({str(b.get("bore", "")) for b in bearings_raw})
    cas = casing if casing is not None else _casing(spec, bores, casing_modes, speeds_rpm, casing_geometry, housing)
    from .model import casing_to_rotor  # rotor frame from the casing's shaft axis

    # shafts
    shafts = []
    from_bores = {}  # shaft name -> True when its centre comes from the housing's bore centres
    for i, s in enumerate(raw["shafts"]):
        w = f"{src}: shafts[{i}]"
        disks = []
        for j, d in enumerate(s.get("disks", [])):
            wd = f"{w}.disks[{j}]"
            with _where(wd):
                if "outer_radius_m" in d:
                    extra = set(d) - {"name", "node", "outer_radius_m", "inner_radius_m", "width_m", "density_kg_m3"}
                    if extra:
                        raise ParameterError(f"{wd}: unknown key(s) {sorted(extra)}")
                    node = d.get("node")
                    if isinstance(node, bool) or not isinstance(node, int):
                        raise ParameterError(f"{wd}.node: expected an integer node index, found {node!r}")
                    disks.append(Disk.solid(node, _float(d, "outer_radius_m", wd), _float(d, "width_m", wd),
                                            _float(d, "density_kg_m3", wd, 7850.0),
                                            _float(d, "inner_radius_m", wd, 0.0), str(d.get("name", ""))))
                else:
                    disks.append(Disk(**_take(d, Disk, wd)))
        kw = _take(s, Shaft, w, skip=("disks",))
        for k in ("node_z_m",):
            if k not in kw:
                raise ParameterError(f"{w}.{k}: missing")
        if "centre_xy_m" not in kw:
            # from the casing's bore centres of this shaft's bearings
            mine = [b for b in bearings_raw if b.get("shaft") == s.get("name")]
            cs = [cas.bore_centres_m.get(str(b.get("bore"))) for b in mine]
            cs = [c for c in cs if c is not None]
            if not cs:
                raise ParameterError(f"{w}.centre_xy_m: missing, and the casing gives no bore centres for its bearings")
            c = casing_to_rotor(cas) @ np.mean(cs, axis=0)
            kw["centre_xy_m"] = (float(c[0]), float(c[1]))
            from_bores[str(s.get("name"))] = True
        with _where(w):
            shafts.append(Shaft(disks=tuple(disks), **kw))
    bearings = []
    for i, b in enumerate(bearings_raw):
        w = f"{src}: bearings[{i}]"
        with _where(w):
            bearings.append(Bearing(**_take(b, Bearing, w)))
    meshes = []
    for i, m in enumerate(raw["meshes"]):
        w = f"{src}: meshes[{i}]"
        kw = _take(m, MeshSpec, w, skip=("gear",))
        if "gear" in m:
            from .gear import GearPairSpec

            gk = _take(m["gear"], GearPairSpec, f"{w}.gear")
            try:
                kw["gear"] = GearPairSpec(**gk)
            except ParameterError as exc:
                raise ParameterError(f"{src}: {_gear_keys(str(exc), i)}") from None
            except (TypeError, ValueError) as exc:
                raise ParameterError(f"{w}.gear: {exc}") from None
            _check_gear_fit(spec, i, m, kw["gear"], shafts, from_bores)
        with _where(w):
            if "teeth" in kw:
                kw["teeth"] = tuple(int(x) for x in kw["teeth"])
            meshes.append(MeshSpec(**kw))
    with _where(f"{src}: drive"):
        drive = Drive(**_take(raw["drive"], Drive, f"{src}: drive"))
    imb, bows = [], []
    for i, d in enumerate(raw.get("imbalances", [])):
        with _where(f"{src}: imbalances[{i}]"):
            imb.append(Imbalance(**_take(d, Imbalance, f"{src}: imbalances[{i}]")))
    for i, d in enumerate(raw.get("bows", [])):
        with _where(f"{src}: bows[{i}]"):
            bows.append(Bow(**_take(d, Bow, f"{src}: bows[{i}]")))
    imb, bows = tuple(imb), tuple(bows)
    zeta = raw.get("run", {}).get("rotor_damping_ratio", 0.02)
    with _where(f"{src}: run.rotor_damping_ratio"):
        zeta = float(zeta)
    with _where(src):
        return GearboxConfig(tuple(shafts), tuple(bearings), tuple(meshes), drive, cas, imb, bows, zeta,
                             name=spec.name)
