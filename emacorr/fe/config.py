"""HousingConfig: the parametric description of the gearbox housing, and its TOML loader.

Frame (used by every part of ``emacorr.fe``): origin at the centre of the
bottom plate's mid-surface; **+X along the shafts** (the end walls are the
planes x = -length/2, "front", and x = +length/2, "rear"); +Y across the
shaft pair; +Z up.  The box dimensions are mid-surface dimensions, in metres.
Bore centres sit at ``(+-length/2, offset_y -+ centre_distance/2, axis_height_z)``;
shaft 1 is the one at the smaller y.

All values are SI.  The defaults (``emacorr/data/housing_nasa.toml``) describe
the NASA gear-noise rig; most of them are engineering estimates, marked
``[est]`` in that file and listed in ``docs/fe.md``.
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass, fields, replace
from importlib import resources
from pathlib import Path
from typing import Any

from ..errors import EmacorrFileError, ParameterError

__all__ = ["WALLS", "HousingConfig", "LumpedMass", "Rib", "Sensor", "default_config_path", "load_config"]

#: wall names: top/bottom (z = H / 0), sides (y = -W/2 / +W/2), ends (x = -L/2 / +L/2)
WALLS = ("top", "bottom", "side_y-", "side_y+", "end_x-", "end_x+")
BOLT_EDGES = ("x-", "x+", "y-", "y+")
# the largest plate mesh the housing builder accepts (about 1.2 million DOFs: a few GB in the eigen-solution)
MAX_MESH_NODES = 200_000
MOUNTINGS = ("clamped", "springs", "free")


@dataclass(frozen=True)
class Rib:
    """A stiffening rib: beam of rectangular section ``width_m x height_m`` on a wall grid line.

    ``along`` is the rib direction ("x", "y" or "z", in the wall's plane);
    ``position_m`` the coordinate across it in the wall plane (for a top-plate
    rib along x: its y).  The section's height is normal to the wall.
    """

    wall: str
    along: str
    position_m: float
    width_m: float
    height_m: float


@dataclass(frozen=True)
class LumpedMass:
    """A point mass (translations only) at the mesh node nearest to ``xyz_m``."""

    name: str
    xyz_m: tuple[float, float, float]
    mass_kg: float


@dataclass(frozen=True)
class Sensor:
    """A named sensor position; the model exposes the nearest mesh node."""

    name: str
    xyz_m: tuple[float, float, float]


# (toml section, toml key) -> field name
_TOML_MAP: dict[tuple[str, str], str] = {
    ("material", "youngs_modulus_pa"): "youngs_modulus_pa",
    ("material", "poisson_ratio"): "poisson_ratio",
    ("material", "density_kg_m3"): "density_kg_m3",
    ("box", "length_x_m"): "length_x_m",
    ("box", "width_y_m"): "width_y_m",
    ("box", "height_z_m"): "height_z_m",
    ("thickness", "top_m"): "t_top_m",
    ("thickness", "bottom_m"): "t_bottom_m",
    ("thickness", "side_m"): "t_side_m",
    ("thickness", "end_m"): "t_end_m",
    ("bores", "centre_distance_m"): "centre_distance_m",
    ("bores", "diameter_m"): "bore_diameter_m",
    ("bores", "axis_height_z_m"): "axis_height_z_m",
    ("bores", "offset_y_m"): "bore_offset_y_m",
    ("bores", "boss_size_m"): "boss_size_m",
    ("bores", "boss_thickness_m"): "boss_thickness_m",
    ("bores", "bearing_mass_kg"): "bearing_mass_kg",
    ("mounting", "kind"): "mounting",
    ("mounting", "bolt_edges"): "bolt_edges",
    ("mounting", "spring_stiffness_n_m2"): "spring_stiffness_n_m2",
    ("flanges", "width_m"): "flange_width_m",
    ("flanges", "thickness_m"): "flange_thickness_m",
    ("mesh", "element_size_m"): "element_size_m",
    ("mesh", "ring_layers"): "ring_layers",
    ("damping", "modal_damping_ratio"): "damping_ratio",
}
_FIELD_TO_TOML = {v: f"[{s}] {k}" for (s, k), v in _TOML_MAP.items()}


def _where(name: str) -> str:
    t = _FIELD_TO_TOML.get(name)
    return f"HousingConfig.{name}" + (f" (TOML {t})" if t else "")


@dataclass(frozen=True)
class HousingConfig:
    """Parameters of the welded rectangular steel gearbox housing (SI units).

    Frame: origin at the centre of the bottom plate's mid-surface, +X along the
    shafts (end walls at x = -+length_x_m/2, "front"/"rear"), +Y across the
    shaft pair, +Z up.  Dimensions are mid-surface dimensions.

    Walls: ``t_top_m`` (z = H), ``t_bottom_m`` (z = 0), ``t_side_m`` (y = -+W/2),
    ``t_end_m`` (x = -+L/2).  Each end wall holds two bearing bores of
    ``bore_diameter_m`` whose centres are ``centre_distance_m`` apart at height
    ``axis_height_z_m``, each inside a square boss region of side
    ``boss_size_m`` meshed as a ring (nodes on the bore circle) with thickness
    ``boss_thickness_m``; ``bearing_mass_kg`` per bore is spread over its ring.

    Mounting: ``"clamped"`` fixes all 6 DOFs of the nodes on the bottom edges
    named in ``bolt_edges`` ("x-", "x+", "y-", "y+"); ``"springs"`` ties those
    nodes to fixed ground nodes by translational springs of
    ``spring_stiffness_n_m2`` (kx, ky, kz in N/m per metre of bolt line, shared
    out to the nodes by tributary length, so the support does not change with
    the mesh); ``"free"`` leaves the box
    free-free (6 rigid-body modes).  Base flanges (``flange_width_m`` > 0) are
    beams along the bolt lines; ribs and lumped masses are optional lists.

    ``element_size_m`` is the target plate element size; ``ring_layers`` the
    minimum number of element layers between a bore and its square boss
    boundary (more are used when the element size asks for them).
    """

    youngs_modulus_pa: float = 207e9
    poisson_ratio: float = 0.3
    density_kg_m3: float = 7850.0
    length_x_m: float = 0.250
    width_y_m: float = 0.300
    height_z_m: float = 0.220
    t_top_m: float = 0.00635
    t_bottom_m: float = 0.0127
    t_side_m: float = 0.0095
    t_end_m: float = 0.0095
    centre_distance_m: float = 0.0889
    bore_diameter_m: float = 0.062
    axis_height_z_m: float = 0.115
    bore_offset_y_m: float = 0.0
    boss_size_m: float = 0.0889
    boss_thickness_m: float = 0.019
    bearing_mass_kg: float = 0.25
    mounting: str = "clamped"
    bolt_edges: tuple[str, ...] = BOLT_EDGES
    spring_stiffness_n_m2: tuple[float, float, float] = (1e9, 1e9, 1e9)
    flange_width_m: float = 0.0
    flange_thickness_m: float = 0.0127
    element_size_m: float = 0.0125
    ring_layers: int = 2
    damping_ratio: float = 0.01
    ribs: tuple[Rib, ...] = ()
    masses: tuple[LumpedMass, ...] = ()
    sensors: tuple[Sensor, ...] = ()
    name: str = "housing"

    def __post_init__(self) -> None:
        def positive(name: str, allow_zero: bool = False) -> None:
            val = getattr(self, name)
            try:
                x = float(val)
            except (TypeError, ValueError):
                raise ParameterError(f"{_where(name)}: expected a number, found {val!r}") from None
            ok = math.isfinite(x) and (x >= 0 if allow_zero else x > 0)
            if not ok:
                raise ParameterError(
                    f"{_where(name)}: expected {'>= 0' if allow_zero else '> 0'}, found {val!r}"
                )

        for n in ("youngs_modulus_pa", "density_kg_m3", "length_x_m", "width_y_m", "height_z_m",
                  "t_top_m", "t_bottom_m", "t_side_m", "t_end_m", "centre_distance_m", "bore_diameter_m",
                  "boss_size_m", "boss_thickness_m", "element_size_m", "flange_thickness_m"):
            positive(n)
        for n in ("bearing_mass_kg", "flange_width_m", "damping_ratio"):
            positive(n, allow_zero=True)
        if not (-1.0 < float(self.poisson_ratio) < 0.5):
            raise ParameterError(f"{_where('poisson_ratio')}: expected -1 < nu < 0.5, found {self.poisson_ratio!r}")
        if self.mounting not in MOUNTINGS:
            raise ParameterError(f"{_where('mounting')}: expected one of {MOUNTINGS}, found {self.mounting!r}")
        edges = tuple(self.bolt_edges)
        bad = [e for e in edges if e not in BOLT_EDGES]
        if bad:
            raise ParameterError(f"{_where('bolt_edges')}: expected entries of {BOLT_EDGES}, found {bad}")
        if self.mounting != "free" and not edges:
            raise ParameterError(
                f"{_where('bolt_edges')}: mounting {self.mounting!r} needs at least one bolted bottom edge, found none"
            )
        object.__setattr__(self, "bolt_edges", edges)
        k = tuple(float(x) for x in self.spring_stiffness_n_m2)
        if len(k) != 3 or not all(math.isfinite(x) and x >= 0 for x in k) or (self.mounting == "springs" and max(k) <= 0):
            raise ParameterError(
                f"{_where('spring_stiffness_n_m2')}: expected three finite stiffnesses >= 0 N/m per m of bolt line (not all zero), found {self.spring_stiffness_n_m2!r}"
            )
        object.__setattr__(self, "spring_stiffness_n_m2", k)
        if int(self.ring_layers) != self.ring_layers or int(self.ring_layers) < 1:
            raise ParameterError(f"{_where('ring_layers')}: expected an integer >= 1, found {self.ring_layers!r}")
        if self.damping_ratio >= 1:
            raise ParameterError(f"{_where('damping_ratio')}: expected a fraction < 1 (0.01 = 1 %), found {self.damping_ratio!r}")
        object.__setattr__(self, "ribs", tuple(self.ribs))
        object.__setattr__(self, "masses", tuple(self.masses))
        object.__setattr__(self, "sensors", tuple(self.sensors))
        for r in self.ribs:
            if r.wall not in WALLS:
                raise ParameterError(f"HousingConfig.ribs: wall expected one of {WALLS}, found {r.wall!r}")
            if r.along not in ("x", "y", "z"):
                raise ParameterError(f"HousingConfig.ribs: along expected 'x', 'y' or 'z', found {r.along!r}")
            if not (r.width_m > 0 and r.height_m > 0):
                raise ParameterError(f"HousingConfig.ribs: width_m and height_m expected > 0, found {r.width_m!r}, {r.height_m!r}")
        for m in self.masses:
            if not (math.isfinite(m.mass_kg) and m.mass_kg >= 0):
                raise ParameterError(f"HousingConfig.masses[{m.name!r}]: mass_kg expected >= 0, found {m.mass_kg!r}")
        self._check_size()
        self._check_bores()

    def _check_size(self) -> None:
        """Refuse a mesh too large to solve on a workstation before meshing it (a unit slip, mm
        typed as m, or an element size far below the plate thickness)."""
        area = 2.0 * (self.length_x_m * self.width_y_m + self.length_x_m * self.height_z_m
                      + self.width_y_m * self.height_z_m)
        nodes = area / self.element_size_m**2
        smallest = min(self.length_x_m, self.width_y_m, self.height_z_m)
        if self.element_size_m > smallest / 2:
            raise ParameterError(
                f"{_where('element_size_m')}: expected at most half the smallest box dimension ({smallest / 2:g} m: "
                f"two elements across the {smallest:g} m wall), found {self.element_size_m:g} m")
        if nodes > MAX_MESH_NODES:
            raise ParameterError(
                f"{_where('element_size_m')} = {self.element_size_m:g} m on a box of "
                f"{self.length_x_m:g} x {self.width_y_m:g} x {self.height_z_m:g} m ({area:.4g} m^2 of walls) makes about "
                f"{nodes:.3g} nodes ({6 * nodes:.3g} DOFs); expected at most {MAX_MESH_NODES:,} nodes. Lengths are in "
                f"metres (a housing of 250 mm is length_x_m = 0.25); use a larger element size for a large box")

    def _check_bores(self) -> None:
        """The bores and their square bosses must fit in the end wall."""
        s = self.boss_size_m
        if s < self.bore_diameter_m * 1.15:
            raise ParameterError(
                f"{_where('boss_size_m')}: the square boss must exceed the bore diameter by 15 % "
                f"(>= {1.15 * self.bore_diameter_m:.4g} m for {_where('bore_diameter_m')} = {self.bore_diameter_m:g}), found {s:g} m"
            )
        if s > self.centre_distance_m * (1 + 1e-9):
            raise ParameterError(
                f"{_where('boss_size_m')}: the two bosses of an end wall overlap; expected <= the centre distance "
                f"{self.centre_distance_m:g} m, found {s:g} m"
            )
        ys = (self.bore_offset_y_m - self.centre_distance_m / 2, self.bore_offset_y_m + self.centre_distance_m / 2)
        w2 = self.width_y_m / 2
        margin = min(self.element_size_m, 0.1 * s)
        lo_y, hi_y = min(ys) - s / 2, max(ys) + s / 2
        z = self.axis_height_z_m
        if lo_y < -w2 + margin or hi_y > w2 - margin or z - s / 2 < margin or z + s / 2 > self.height_z_m - margin:
            raise ParameterError(
                "bores do not fit their end wall: bosses span "
                f"y {lo_y:.4g}..{hi_y:.4g} m, z {z - s / 2:.4g}..{z + s / 2:.4g} m, but the wall is "
                f"y {-w2:.4g}..{w2:.4g} m, z 0..{self.height_z_m:.4g} m (with a {margin:.3g} m margin); "
                f"check {_where('bore_diameter_m')}, {_where('boss_size_m')}, {_where('centre_distance_m')}, "
                f"{_where('axis_height_z_m')}, {_where('bore_offset_y_m')}"
            )

    def with_(self, **changes: Any) -> HousingConfig:
        """A copy with some fields changed (validated again)."""
        return replace(self, **changes)


def default_config_path() -> Path:
    """Path of the bundled NASA-rig defaults (``emacorr/data/housing_nasa.toml``)."""
    return Path(str(resources.files("emacorr").joinpath("data/housing_nasa.toml")))


def _tuple3(val, where: str) -> tuple[float, float, float]:
    try:
        t = tuple(float(x) for x in val)
    except (TypeError, ValueError):
        raise ParameterError(f"{where}: expected three numbers, found {val!r}") from None
    if len(t) != 3:
        raise ParameterError(f"{where}: expected three numbers, found {len(t)}")
    return t  # type: ignore[return-value]


def config_from_dict(data: dict, *, source: str = "<dict>") -> HousingConfig:
    """Build a :class:`HousingConfig` from a parsed TOML mapping (sections as in the bundled file).

    Unknown sections or keys are refused with an error naming them.
    """
    kw: dict[str, Any] = {}
    known_sections = {s for s, _ in _TOML_MAP} | {"ribs", "masses", "sensors", "name"}
    for sec, body in data.items():
        if sec not in known_sections:
            raise ParameterError(f"{source}: unknown section [{sec}]; expected one of {sorted(known_sections)}")
        if sec == "name":
            kw["name"] = str(body)
            continue
        if sec in ("ribs", "masses", "sensors"):
            continue
        if not isinstance(body, dict):
            raise ParameterError(f"{source}: [{sec}] must be a table, found {type(body).__name__}")
        for key, val in body.items():
            f = _TOML_MAP.get((sec, key))
            if f is None:
                allowed = sorted(k for s, k in _TOML_MAP if s == sec)
                raise ParameterError(f"{source}: unknown key {key!r} in [{sec}]; expected one of {allowed}")
            if f in ("bolt_edges",):
                val = tuple(str(x) for x in val)
            elif f == "spring_stiffness_n_m2":
                val = _tuple3(val, f"{source}: [{sec}] {key}")
            elif f == "mounting":
                val = str(val)
            elif f == "ring_layers":
                val = int(val) if isinstance(val, (int, float)) and float(val).is_integer() else val
            elif not isinstance(val, (int, float)) or isinstance(val, bool):
                raise ParameterError(f"{source}: [{sec}] {key}: expected a number, found {val!r}")
            else:
                val = float(val)
            kw[f] = val
    try:
        kw["ribs"] = tuple(
            Rib(str(r["wall"]), str(r["along"]), float(r["position_m"]), float(r["width_m"]), float(r["height_m"]))
            for r in data.get("ribs", [])
        )
        kw["masses"] = tuple(
            LumpedMass(str(m["name"]), _tuple3(m["xyz_m"], f"{source}: [[masses]] xyz_m"), float(m["mass_kg"]))
            for m in data.get("masses", [])
        )
        kw["sensors"] = tuple(
            Sensor(str(s["name"]), _tuple3(s["xyz_m"], f"{source}: [[sensors]] xyz_m")) for s in data.get("sensors", [])
        )
    except KeyError as exc:
        raise ParameterError(f"{source}: a [[ribs]]/[[masses]]/[[sensors]] entry lacks key {exc}") from None
    try:
        return HousingConfig(**kw)
    except ParameterError as exc:
        raise ParameterError(f"{source}: {exc}") from None


def load_config(path: str | Path | None = None, **overrides: Any) -> HousingConfig:
    """Read a housing TOML file; ``None`` gives the bundled NASA-rig defaults.

    A user file may give only some sections/keys: missing values take the
    :class:`HousingConfig` field defaults (which equal the bundled file's).
    ``overrides`` replace fields after reading (``load_config(t_top_m=0.008)``).
    """
    p = default_config_path() if path is None else Path(path)
    try:
        raw = p.read_bytes()
    except FileNotFoundError:
        raise EmacorrFileError(f"{p}: housing configuration file not found") from None
    except OSError as exc:
        raise EmacorrFileError(f"{p}: cannot read housing configuration ({exc})") from None
    try:
        data = tomllib.loads(raw.decode("utf-8"))
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        raise ParameterError(f"{p}: not a valid TOML file ({exc})") from None
    cfg = config_from_dict(data, source=str(p))
    if overrides:
        names = {f.name for f in fields(HousingConfig)}
        bad = sorted(set(overrides) - names)
        if bad:
            raise ParameterError(f"load_config: unknown HousingConfig field(s) {bad}")
        cfg = replace(cfg, **overrides)
    return cfg
