"""Object definition files: one TOML file describes one rotationally symmetric object.

Every glassware item and distractor is a solid of revolution about its vertical axis,
given by its outer profile. Units are metres and kg/m³; the origin is the centre of the
bottom face (the point resting on the table), z up.

Example (``assets/objects/beaker_250ml.toml``)::

    name = "beaker_250ml"                  # required; letters, digits, '_' and '-'
    description = "Low-form beaker, 250 ml" # optional
    optical_class = "glass"                 # required: glass | absorber | specular | diffuse
    density = 2230.0                        # kg/m³; optional for glass (2230), else required
    rgba = [0.85, 0.92, 0.95, 0.15]         # render colour; optional for glass, else required
    specular = 1.0                          # optional MuJoCo material hints, each in [0, 1]
    shininess = 0.95
    reflectance = 0.05

    [profile]
    points = [[0.0335, 0.0], [0.0350, 0.0015], [0.0350, 0.095]]   # [r, z] pairs
    hollow = true          # open-topped vessel with a cavity (default false: solid body)
    wall = 0.0015          # wall thickness; required when hollow, not allowed otherwise
    cavity_from = 0.0015   # height of the cavity floor; default = wall

    [rest]
    support = "upright"    # optional; the only pose offered: standing on its z = 0 face

    [optics]               # optional: what the ray-traced Kinect (`model="raytraced"`) needs
    ior = 1.47             # glass only: refractive index (borosilicate 1.47, soda-lime 1.52)
    ir_albedo = 0.03       # absorber / diffuse: diffuse reflectance at 830 nm (default:
                           # absorber 0.03, diffuse the rgb colour's mean)
    roughness = 0.15       # specular only: GGX roughness (alpha) of the metal

Meaning of the profile:

- ``points`` is the OUTER radius over height, at least two points, z strictly increasing,
  starting at z = 0 and ending at the top (rim) of the object. Every r is > 0: the bottom
  (z = 0) and, for solid bodies, the top are closed by flat discs. Straight segments join
  the points; add points to round a curve.
- ``hollow = true`` makes an open-topped vessel: above ``cavity_from`` the body is a wall
  of thickness ``wall`` (the outer profile offset inwards, normal to the surface), open at
  the top, with a flat cavity floor at ``cavity_from``. Below it the body is solid glass:
  that is the thick base of a tumbler (cavity_from a few mm), the solid stem and foot of a
  wine glass or goblet (cavity_from at the bottom of the bowl), or the foot of a graduated
  cylinder (cavity_from at the top of the foot). An Erlenmeyer flask or beaker is hollow
  from the base (cavity_from = wall).
- ``hollow = false`` is a closed solid body (a can, a closed bottle, a lidded jar): the
  physics treats it as full, ``density`` is then an effective density (mass / outer volume).

Grasping (optional)::

    break_force = 60.0     # N: squeezing harder than this breaks it (glass; default below)

    [[grasps]]             # taught grasps in the object's frame, best first
    name = "body"
    height = 0.055         # m above the bottom where the finger pads close
    opening = 0.088        # m the gripper opens before closing (default: width + 2 cm)

Every grasp is a side grasp: the gripper comes in horizontally, fingers closing across
the axis, from whichever direction around the axis is reachable and clear (the objects
are solids of revolution). A file without grasps gets one at the highest height in the
middle of the body where the object is narrow enough for the PR2 gripper.

Unknown keys anywhere are rejected, so that a typo does not silently fall back to a default.
"""

from __future__ import annotations

import re
import tomllib
from dataclasses import dataclass, field
from functools import cache
from pathlib import Path
from typing import Any, NoReturn

import numpy as np

from .errors import ObjectDefinitionError
from .profile import offset_inwards

OPTICAL_CLASSES = ("glass", "absorber", "specular", "diffuse")
"""glass: transparent, drops depth; absorber: dark matte, drops depth; specular: shiny
metal, drops depth; diffuse: ordinary opaque object, measured normally."""

SUPPORTS = ("upright",)
GLASS_DENSITY = 2230.0  # kg/m³, borosilicate
GLASS_RGBA = (0.85, 0.92, 0.95, 0.15)
MIN_CAVITY_RADIUS = 5e-4  # m: a cavity narrower than this anywhere is a wall mistake
MIN_RADIUS = 1e-3  # m: a solid thinner than a 2 mm rod anywhere is a profile mistake
MIN_HEIGHT = 5e-3  # m: the shortest object that stands and can be grasped
MAX_DENSITY = 25000.0  # kg/m³: denser than any solid (osmium ≈ 22 600)
_MAX_SIZE = 1.0  # m: larger numbers are almost surely millimetres
_NAME = re.compile(r"^[A-Za-z][A-Za-z0-9_\-]*$")

_TOP_KEYS = {
    "name", "description", "optical_class", "density", "rgba",
    "specular", "shininess", "reflectance", "profile", "rest", "break_force", "grasps",
    "optics",
}
# [optics]: which optical classes each key applies to, and its bounds
_OPTICS_KEYS = {"ior": (("glass",), 1.0, 2.5), "ir_albedo": (("absorber", "diffuse"), 0.0, 1.0),
                "roughness": (("specular",), 0.0, 1.0)}
GLASS_IOR = 1.47  # borosilicate
ABSORBER_IR_ALBEDO = 0.03
METAL_ROUGHNESS = 0.15
_GRASP_KEYS = {"name", "height", "opening"}
GLASS_BREAK_FORCE = 60.0  # N: lab glassware squeezed between two rubber pads
GRIPPER_MAX_OPENING = 0.09  # m, the PR2 gripper
GRASP_MARGIN = 0.02  # m of opening beyond the object's width, where the gripper allows
MIN_GRASP_MARGIN = 0.008  # m: less than this and the open fingers would brush the object
_PROFILE_KEYS = {"points", "hollow", "wall", "cavity_from"}
_REST_KEYS = {"support"}


@dataclass(frozen=True)
class Profile:
    """Outer profile of a solid of revolution, and where it is hollow."""

    points: tuple[tuple[float, float], ...]
    hollow: bool = False
    wall: float | None = None
    cavity_from: float | None = None

    def array(self) -> np.ndarray:
        """The points as an (n, 2) float array of (r, z)."""
        return np.asarray(self.points, dtype=float)

    @property
    def height(self) -> float:
        return self.points[-1][1]

    @property
    def max_radius(self) -> float:
        return max(r for r, _ in self.points)

    @property
    def base_radius(self) -> float:
        """Radius of the flat bottom face the object stands on."""
        return self.points[0][0]

    def inner(self) -> np.ndarray | None:
        """Inner wall (r, z) from the cavity floor to the rim, or None for a solid body."""
        if not self.hollow:
            return None
        return _inner(self.points, self.wall, self.cavity_from)


@dataclass(frozen=True)
class Grasp:
    """A taught side grasp in the object's frame: pads close `height` above the bottom."""

    name: str
    height: float
    opening: float


@dataclass(frozen=True)
class ObjectDefinition:
    """One object as its definition file describes it (hashable: geometry caches by it)."""

    name: str
    optical_class: str
    profile: Profile
    density: float
    rgba: tuple[float, float, float, float]
    description: str = ""
    specular: float | None = None
    shininess: float | None = None
    reflectance: float | None = None
    support: str = "upright"
    break_force: float = float("inf")  # N
    grasps: tuple[Grasp, ...] = ()
    ior: float = GLASS_IOR  # glass: refractive index
    ir_albedo: float | None = None  # absorber / diffuse: reflectance at 830 nm
    roughness: float = METAL_ROUGHNESS  # specular: GGX alpha
    source: str = field(default="", compare=False)

    @property
    def infrared_albedo(self) -> float:
        """Diffuse reflectance at the Kinect's 830 nm (absorber and diffuse objects)."""
        if self.ir_albedo is not None:
            return self.ir_albedo
        if self.optical_class == "absorber":
            return ABSORBER_IR_ALBEDO
        return float(np.mean(self.rgba[:3]))


@cache
def _inner(points: tuple[tuple[float, float], ...], wall: float, cavity_from: float) -> np.ndarray:
    inner = offset_inwards(np.asarray(points, dtype=float), wall, cavity_from)
    inner.setflags(write=False)
    return inner


def load_definition(path: str | Path) -> ObjectDefinition:
    """Read and validate one definition file."""
    path = Path(path)
    source = path.name
    try:
        data = tomllib.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise ObjectDefinitionError(source, "file", f"no such file: {path}") from None
    except tomllib.TOMLDecodeError as exc:
        raise ObjectDefinitionError(source, "file", f"not valid TOML ({exc})") from None
    return parse_definition(data, source=source, origin=str(path))


def parse_definition(data: dict[str, Any], source: str = "<dict>", origin: str = "") -> ObjectDefinition:
    """Validate an already-parsed TOML table; `source` names it in error messages."""
    v = _Validator(source)
    v.no_unknown(data, _TOP_KEYS, "")
    name = v.string(data, "name", required=True)
    if not _NAME.match(name):
        v.fail("name", f"must start with a letter and hold only letters, digits, '_' or '-' (got {name!r})")
    optical = v.string(data, "optical_class", required=True)
    if optical not in OPTICAL_CLASSES:
        v.fail("optical_class", f"must be one of {', '.join(OPTICAL_CLASSES)} (got {optical!r})")
    glass = optical == "glass"
    density = v.number(data, "density", required=not glass, why="for a non-glass object")
    density = GLASS_DENSITY if density is None else density
    if not 0 < density <= MAX_DENSITY:
        v.fail("density", f"must be > 0 and at most {MAX_DENSITY:g} kg/m³ (got {density})")
    rgba = v.rgba(data, required=not glass)
    hints = {k: v.unit(data, k) for k in ("specular", "shininess", "reflectance")}
    profile = _profile(v, data.get("profile"))
    rest = data.get("rest", {})
    if not isinstance(rest, dict):
        v.fail("rest", "must be a table ([rest])")
    v.no_unknown(rest, _REST_KEYS, "rest.")
    support = v.string(rest, "support", prefix="rest.") or "upright"
    if support not in SUPPORTS:
        v.fail("rest.support", f"must be one of {', '.join(SUPPORTS)} (got {support!r})")
    break_force = v.number(data, "break_force")
    if break_force is not None and break_force <= 0:
        v.fail("break_force", f"must be > 0 N (got {break_force})")
    if break_force is None:
        break_force = GLASS_BREAK_FORCE if glass else float("inf")
    grasps = _grasps(v, data.get("grasps"), profile)
    optics = _optics(v, data.get("optics", {}), optical)
    return ObjectDefinition(
        break_force=break_force,
        grasps=grasps,
        name=name,
        optical_class=optical,
        profile=profile,
        density=float(density),
        rgba=rgba or GLASS_RGBA,
        description=v.string(data, "description") or "",
        support=support,
        source=origin or source,
        **hints,
        **optics,
    )


def _optics(v: _Validator, table: Any, optical: str) -> dict[str, float]:
    if not isinstance(table, dict):
        v.fail("optics", "must be a table ([optics])")
    v.no_unknown(table, set(_OPTICS_KEYS), "optics.")
    values = {}
    for key, (classes, low, high) in _OPTICS_KEYS.items():
        value = v.number(table, key, prefix="optics.")
        if value is None:
            continue
        if optical not in classes:
            v.fail(f"optics.{key}", f"applies to {' and '.join(classes)} objects, not {optical}")
        if not low <= value <= high or (key == "ior" and value == low):
            v.fail(f"optics.{key}", f"must lie in {'(' if key == 'ior' else '['}{low}, {high}] "
                                    f"(got {value})")
        values[key] = float(value)
    return values


def _profile(v: _Validator, table: Any) -> Profile:
    if table is None:
        v.fail("profile", "missing table [profile]")
    if not isinstance(table, dict):
        v.fail("profile", "must be a table ([profile])")
    v.no_unknown(table, _PROFILE_KEYS, "profile.")
    points = _points(v, table.get("points"))
    hollow = table.get("hollow", False)
    if not isinstance(hollow, bool):
        v.fail("profile.hollow", f"must be true or false (got {hollow!r})")
    wall = v.number(table, "wall", prefix="profile.", required=hollow, why="when hollow = true")
    cavity_from = v.number(table, "cavity_from", prefix="profile.")
    if not hollow:
        for key, value in (("wall", wall), ("cavity_from", cavity_from)):
            if value is not None:
                v.fail(f"profile.{key}", "only allowed when hollow = true")
        return Profile(points=points)
    if wall <= 0:
        v.fail("profile.wall", f"must be > 0 m (got {wall})")
    cavity_from = wall if cavity_from is None else cavity_from
    height = points[-1][1]
    if not 0 < cavity_from < height:
        v.fail("profile.cavity_from", f"must lie between 0 and the top z = {height} m (got {cavity_from})")
    for i, (r, z) in enumerate(points):
        if z >= cavity_from and wall >= r:
            v.fail("profile.wall", f"must be less than the outer radius (got wall {wall} >= r {r} at profile.points[{i}])")
    profile = Profile(points=points, hollow=True, wall=wall, cavity_from=cavity_from)
    inner = profile.inner()
    k = int(np.argmin(inner[:, 0]))
    if inner[k, 0] < MIN_CAVITY_RADIUS:
        v.fail(
            "profile.wall",
            f"a {wall} m wall closes the cavity at z = {inner[k, 1]:.4f} m (inner radius "
            f"{inner[k, 0]:.4f} m); thin the wall or raise profile.cavity_from",
        )
    return profile


def _grasps(v: _Validator, raw: Any, profile: Profile) -> tuple[Grasp, ...]:
    if raw is None:
        return (_default_grasp(v, profile),)
    if not isinstance(raw, list) or not raw or not all(isinstance(g, dict) for g in raw):
        v.fail("grasps", "expected one or more [[grasps]] tables")
    grasps = []
    for i, table in enumerate(raw):
        prefix = f"grasps[{i}]."
        v.no_unknown(table, _GRASP_KEYS, prefix)
        height = v.number(table, "height", prefix=prefix, required=True)
        if not 0 < height < profile.height:
            v.fail(prefix + "height", f"must lie between 0 and the top z = {profile.height} m "
                                      f"(got {height})")
        width = 2 * _radius_at(profile, height)
        opening = v.number(table, "opening", prefix=prefix)
        opening = min(width + GRASP_MARGIN, GRIPPER_MAX_OPENING) if opening is None else opening
        if not width + MIN_GRASP_MARGIN <= opening <= GRIPPER_MAX_OPENING + 1e-9:
            v.fail(prefix + "opening", f"must exceed the object's width {width:.3f} m there by "
                                       f"{MIN_GRASP_MARGIN} m and be at most "
                                       f"{GRIPPER_MAX_OPENING} m (got {opening})")
        grasps.append(Grasp(name=v.string(table, "name", prefix=prefix) or f"grasp_{i}",
                            height=height, opening=opening))
    return tuple(grasps)


def _radius_at(profile: Profile, z: float) -> float:
    return float(np.interp(z, profile.array()[:, 1], profile.array()[:, 0]))


def _default_grasp(v: _Validator, profile: Profile) -> Grasp:
    """The highest height in [25 %, 80 %] of the object where the gripper fits around it."""
    for z in np.linspace(0.8, 0.25, 23) * profile.height:
        width = 2 * _radius_at(profile, float(z))
        if width + MIN_GRASP_MARGIN <= GRIPPER_MAX_OPENING:
            return Grasp(name="default", height=float(z),
                         opening=min(width + GRASP_MARGIN, GRIPPER_MAX_OPENING))
    v.fail("grasps", "the object is too wide for the PR2 gripper everywhere between 25 % and "
                     "80 % of its height; declare [[grasps]] or make it narrower")


def _points(v: _Validator, raw: Any) -> tuple[tuple[float, float], ...]:
    if raw is None:
        v.fail("profile.points", "missing; expected [[r, z], ...] in metres")
    if not isinstance(raw, list) or len(raw) < 2:
        v.fail("profile.points", "expected a list of at least two [r, z] pairs")
    points = []
    for i, pair in enumerate(raw):
        where = f"profile.points[{i}]"
        if not (isinstance(pair, list) and len(pair) == 2 and all(_is_number(x) for x in pair)):
            v.fail(where, f"expected [r, z], two finite numbers in metres (got {pair!r})")
        r, z = float(pair[0]), float(pair[1])
        if r < MIN_RADIUS:
            v.fail(where, f"r must be at least {MIN_RADIUS} m (got {r})")
        if max(r, z) > _MAX_SIZE:
            v.fail(where, f"expected metres; {max(r, z)} looks like millimetres")
        if i == 0 and z != 0:
            v.fail(where, f"z of the first point must be 0, the bottom on the table (got {z})")
        if i > 0 and z <= points[-1][1]:
            v.fail(where, f"z must increase (got {z} after {points[-1][1]})")
        points.append((r, z))
    if points[-1][1] < MIN_HEIGHT:
        v.fail("profile.points", f"the object must be at least {MIN_HEIGHT} m tall (got "
                                 f"{points[-1][1]})")
    return tuple(points)


def _is_number(x: Any) -> bool:
    """A finite int or float (TOML also reads nan and inf)."""
    return isinstance(x, (int, float)) and not isinstance(x, bool) and np.isfinite(x)


class _Validator:
    """Typed field access that raises ObjectDefinitionError naming the source and field."""

    def __init__(self, source: str) -> None:
        self.source = source

    def fail(self, field_name: str, message: str) -> NoReturn:
        raise ObjectDefinitionError(self.source, field_name, message)

    def no_unknown(self, table: dict[str, Any], allowed: set[str], prefix: str) -> None:
        for key in table:
            if key not in allowed:
                self.fail(f"{prefix}{key}", f"unknown key; allowed: {', '.join(sorted(allowed))}")

    def string(self, table: dict, key: str, required: bool = False, prefix: str = "") -> str | None:
        value = table.get(key)
        if value is None:
            if required:
                self.fail(prefix + key, "missing (a string is required)")
            return None
        if not isinstance(value, str):
            self.fail(prefix + key, f"must be a string (got {value!r})")
        return value

    def number(self, table: dict, key: str, prefix: str = "", required: bool = False, why: str = "") -> float | None:
        value = table.get(key)
        if value is None:
            if required:
                self.fail(prefix + key, f"missing (a number is required {why})" if why else "missing (a number is required)")
            return None
        if not _is_number(value):
            self.fail(prefix + key, f"must be a finite number (got {value!r})")
        return float(value)

    def unit(self, table: dict, key: str) -> float | None:
        value = self.number(table, key)
        if value is not None and not 0.0 <= value <= 1.0:
            self.fail(key, f"must lie in [0, 1] (got {value})")
        return value

    def rgba(self, table: dict, required: bool) -> tuple[float, float, float, float] | None:
        value = table.get("rgba")
        if value is None:
            if required:
                self.fail("rgba", "missing (four numbers in [0, 1] are required for a non-glass object)")
            return None
        if not (isinstance(value, list) and len(value) == 4 and all(_is_number(x) and 0 <= x <= 1 for x in value)):
            self.fail("rgba", f"expected four numbers in [0, 1] (got {value!r})")
        return tuple(float(x) for x in value)
