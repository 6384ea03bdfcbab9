"""Updating parameters: TOML key paths of the housing configuration, with bounds.

A parameter is named by its key path in the housing TOML (``emacorr/data/housing_nasa.toml``):

==================================================  ==============================================
key path                                            what it changes (kind)
==================================================  ==============================================
``thickness.top_m`` / ``bottom_m`` / ``side_m`` /   plate thickness of one wall group (both side
``end_m``                                           walls, both end walls) -- ``shell_thickness``
``bores.boss_thickness_m``                          the four bearing bosses -- ``shell_thickness``
``material.youngs_modulus_pa``                      E of the (one) material -- ``youngs_modulus``
``material.density_kg_m3``                          rho of the material -- ``density``
``material.poisson_ratio``                          nu -- ``poisson_ratio``
``bores.bearing_mass_kg``                           mass per bore, spread on its ring -- ``bearing_mass``
``masses.NAME.mass_kg`` or ``masses[i].mass_kg``    a lumped mass (by name or 0-based index) -- ``point_mass``
``mounting.spring_stiffness_n_m2[i]``               mount stiffness kx, ky or kz (i = 0, 1, 2); without
                                                    ``[i]`` all three together (they must be equal) -- ``spring``
``flanges.width_m`` / ``flanges.thickness_m``       base flange beam section -- ``beam_section``
``ribs[i].width_m`` / ``ribs[i].height_m``          section of rib i (0-based) -- ``beam_section``
==================================================  ==============================================

Everything else (box dimensions, bore positions, mesh size, lumped-mass positions) changes the
mesh and is refused: updating must not turn a mesh change into a "parameter" (docs/update.md).

``KEY[:LO:HI]`` (the CLI's ``--parameter``) parses with :func:`parse_parameter`; without bounds a
positive start value gets ``[start/2, 2 start]``.  :func:`apply` returns a new
:class:`~emacorr.fe.HousingConfig` with the values set; the TOML text of an updated housing is
written by :mod:`emacorr.update.configfile`.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, replace

from ..errors import ParameterError
from ..fe.config import HousingConfig

__all__ = ["KINDS", "Parameter", "apply", "current_value", "make_parameter", "parse_parameter", "resolve_key"]

#: section.key -> (HousingConfig field, kind)
_SIMPLE: dict[str, tuple[str, str]] = {
    "thickness.top_m": ("t_top_m", "shell_thickness"),
    "thickness.bottom_m": ("t_bottom_m", "shell_thickness"),
    "thickness.side_m": ("t_side_m", "shell_thickness"),
    "thickness.end_m": ("t_end_m", "shell_thickness"),
    "bores.boss_thickness_m": ("boss_thickness_m", "shell_thickness"),
    "material.youngs_modulus_pa": ("youngs_modulus_pa", "youngs_modulus"),
    "material.density_kg_m3": ("density_kg_m3", "density"),
    "material.poisson_ratio": ("poisson_ratio", "poisson_ratio"),
    "bores.bearing_mass_kg": ("bearing_mass_kg", "bearing_mass"),
    "flanges.width_m": ("flange_width_m", "beam_section"),
    "flanges.thickness_m": ("flange_thickness_m", "beam_section"),
}
#: keys that move nodes or change the mesh: refused with this reason
_MESH_KEYS = ("box.", "bores.centre_distance_m", "bores.diameter_m", "bores.axis_height_z_m", "bores.offset_y_m",
              "bores.boss_size_m", "mesh.", "sensors")
KINDS = ("shell_thickness", "youngs_modulus", "density", "poisson_ratio", "bearing_mass", "point_mass", "spring",
         "beam_section")
#: wall group (shell_thickness field) -> wall codes of the mesh (emacorr.fe.mesh._WALL_CODE; bosses are 6+)
WALL_CODES: dict[str, tuple[int, ...]] = {
    "t_top_m": (0,), "t_bottom_m": (1,), "t_side_m": (2, 3), "t_end_m": (4, 5), "boss_thickness_m": (6, 7, 8, 9),
}

_INDEXED = re.compile(r"^(?P<sec>masses|ribs)\[(?P<i>\d+)\]\.(?P<key>\w+)$")
_SPRING = re.compile(r"^mounting\.spring_stiffness_n_m2(\[(?P<i>\d+)\])?$")


@dataclass(frozen=True)
class Target:
    """Where a key path points: ``kind``, the HousingConfig ``field``, and an ``index`` (list entry or
    spring component, -1 for all three) and ``sub`` (the entry's field) where needed."""

    key: str
    kind: str
    field: str
    index: int = -1
    sub: str = ""


def _allowed() -> str:
    return ", ".join([*_SIMPLE, "masses.NAME.mass_kg", "masses[i].mass_kg", "mounting.spring_stiffness_n_m2[i]",
                      "ribs[i].width_m", "ribs[i].height_m"])


def resolve_key(cfg: HousingConfig, key: str) -> Target:
    """The :class:`Target` of ``key`` in ``cfg``; ParameterError naming the key when it is unknown,
    changes the mesh, or points at something ``cfg`` does not have."""
    k = str(key).strip()
    if k in _SIMPLE:
        f, kind = _SIMPLE[k]
        return Target(k, kind, f)
    m = _SPRING.match(k)
    if m:
        i = -1 if m.group("i") is None else int(m.group("i"))
        if i > 2:
            raise ParameterError(f"parameter {k!r}: spring_stiffness_n_m2 has components [0], [1], [2] (kx, ky, kz)")
        if i < 0 and len(set(cfg.spring_stiffness_n_m2)) != 1:
            raise ParameterError(
                f"parameter {k!r}: the three mount stiffnesses differ ({cfg.spring_stiffness_n_m2}); "
                "name one component, e.g. mounting.spring_stiffness_n_m2[2] for kz")
        return Target(k, "spring", "spring_stiffness_n_m2", i)
    m = _INDEXED.match(k)
    name_match = re.match(r"^masses\.(?P<name>[^.\[\]]+)\.(?P<key>\w+)$", k)
    if m or name_match:
        if m:
            sec, i, sub = m.group("sec"), int(m.group("i")), m.group("key")
        else:
            sec, sub = "masses", name_match.group("key")
            names = [lm.name for lm in cfg.masses]
            if name_match.group("name") not in names:
                raise ParameterError(
                    f"parameter {k!r}: the housing has no lumped mass named {name_match.group('name')!r} "
                    f"(its [[masses]]: {names or 'none'}); add one to the --config TOML, e.g. with mass_kg = 0")
            i = names.index(name_match.group("name"))
        items = cfg.masses if sec == "masses" else cfg.ribs
        if i >= len(items):
            raise ParameterError(f"parameter {k!r}: the housing has {len(items)} [[{sec}]] entries (0-based index)")
        allowed = ("mass_kg",) if sec == "masses" else ("width_m", "height_m")
        if sub not in allowed:
            why = " (a lumped mass's position is not differentiable on a fixed mesh)" if sub == "xyz_m" else ""
            raise ParameterError(f"parameter {k!r}: expected one of {[f'{sec}[{i}].{a}' for a in allowed]}{why}")
        return Target(k, "point_mass" if sec == "masses" else "beam_section", sec, i, sub)
    if k.startswith(_MESH_KEYS) or k.startswith(("masses.", "ribs.")):
        raise ParameterError(
            f"parameter {k!r}: changes the mesh or moves nodes, so it cannot be updated on a fixed mesh "
            f"(see docs/update.md); updatable keys: {_allowed()}")
    raise ParameterError(f"parameter {k!r}: unknown key path; expected one of {_allowed()}")


def current_value(cfg: HousingConfig, t: Target) -> float:
    if t.kind == "spring":
        return float(cfg.spring_stiffness_n_m2[max(t.index, 0)])
    if t.field == "masses":
        return float(cfg.masses[t.index].mass_kg)
    if t.field == "ribs":
        return float(getattr(cfg.ribs[t.index], t.sub))
    return float(getattr(cfg, t.field))


@dataclass(frozen=True)
class Parameter:
    """One updating parameter: ``key`` (TOML key path), bounds ``lower`` <= value <= ``upper``
    (SI units of the key), its ``start`` value in the configuration, its ``kind`` (:data:`KINDS`).

    ``scale`` is the value the estimator divides by (the start value, or the bound range when the
    start is 0): parameters are estimated as dimensionless ``value / scale``.
    """

    key: str
    lower: float
    upper: float
    start: float
    kind: str
    target: Target

    def __post_init__(self) -> None:
        lo, hi, s = float(self.lower), float(self.upper), float(self.start)
        if not all(math.isfinite(x) for x in (lo, hi, s)):
            raise ParameterError(f"parameter {self.key!r}: bounds and start must be finite, found {lo}, {hi}, {s}")
        if not lo < hi:
            raise ParameterError(f"parameter {self.key!r}: expected LO < HI, found {lo:g}:{hi:g}")
        if not lo <= s <= hi:
            raise ParameterError(
                f"parameter {self.key!r}: the bounds {lo:g}:{hi:g} exclude the start value {s:g} of the housing "
                "configuration; widen them or start from another --config")
        if self.kind in ("shell_thickness", "youngs_modulus", "density", "beam_section") and lo <= 0:
            raise ParameterError(f"parameter {self.key!r}: the lower bound must be > 0 for a {self.kind}, found {lo:g}")
        if self.kind in ("point_mass", "bearing_mass", "spring") and lo < 0:
            raise ParameterError(f"parameter {self.key!r}: the lower bound must be >= 0, found {lo:g}")
        if self.kind == "poisson_ratio" and not (lo > -1 and hi < 0.5):
            raise ParameterError(f"parameter {self.key!r}: bounds must lie in (-1, 0.5), found {lo:g}:{hi:g}")

    @property
    def scale(self) -> float:
        return abs(self.start) if self.start != 0 else (self.upper - self.lower)


def make_parameter(cfg: HousingConfig, key: str, lower: float | None = None, upper: float | None = None) -> Parameter:
    """A :class:`Parameter` for ``key`` in ``cfg``; default bounds ``[start/2, 2 start]`` (start > 0)."""
    t = resolve_key(cfg, key)
    s = current_value(cfg, t)
    if t.kind == "spring" and cfg.mounting != "springs":
        raise ParameterError(
            f"parameter {key!r}: the housing is mounted {cfg.mounting!r}, so the modes do not depend on the mount "
            "stiffness; set [mounting] kind = \"springs\" in the --config TOML")
    if t.kind == "beam_section" and t.field.startswith("flange") and cfg.flange_width_m <= 0:
        raise ParameterError(f"parameter {key!r}: the housing has no base flanges ([flanges] width_m = 0), so the "
                             "modes do not depend on it")
    if lower is None or upper is None:
        if s <= 0 and t.kind != "poisson_ratio":
            raise ParameterError(f"parameter {key!r}: start value {s:g}; give bounds as {key}:LO:HI")
        if t.kind == "poisson_ratio":
            lower = 0.2 if lower is None else lower
            upper = 0.45 if upper is None else upper
        lower = 0.5 * s if lower is None else lower
        upper = 2.0 * s if upper is None else upper
    return Parameter(t.key, float(lower), float(upper), s, t.kind, t)


def parse_parameter(cfg: HousingConfig, text: str, *, option: str = "--parameter") -> Parameter:
    """``"KEY"`` or ``"KEY:LO:HI"`` -> :class:`Parameter`; errors name ``option``."""
    parts = str(text).split(":")
    if len(parts) not in (1, 3):
        raise ParameterError(f"{option} {text!r}: expected KEY or KEY:LO:HI (e.g. thickness.top_m:0.005:0.008)")
    lo = hi = None
    if len(parts) == 3:
        try:
            lo, hi = float(parts[1]), float(parts[2])
        except ValueError:
            raise ParameterError(f"{option} {text!r}: LO and HI must be numbers, found {parts[1]!r}, {parts[2]!r}") from None
    try:
        return make_parameter(cfg, parts[0], lo, hi)
    except ParameterError as exc:
        raise ParameterError(f"{option} {text!r}: {exc}") from None


def apply(cfg: HousingConfig, params, values) -> HousingConfig:
    """A new configuration with ``values`` (same order as ``params``) set (validated again)."""
    changes: dict = {}
    masses = list(cfg.masses)
    ribs = list(cfg.ribs)
    k = list(cfg.spring_stiffness_n_m2)
    for p, v in zip(params, values, strict=True):
        v = float(v)
        t = p.target
        if t.kind == "spring":
            if t.index < 0:
                k = [v, v, v]
            else:
                k[t.index] = v
            changes["spring_stiffness_n_m2"] = tuple(k)
        elif t.field == "masses":
            masses[t.index] = replace(masses[t.index], mass_kg=v)
            changes["masses"] = tuple(masses)
        elif t.field == "ribs":
            ribs[t.index] = replace(ribs[t.index], **{t.sub: v})
            changes["ribs"] = tuple(ribs)
        else:
            changes[t.field] = v
    return cfg.with_(**changes)
