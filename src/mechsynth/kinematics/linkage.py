"""A planar linkage as data: the description model, its parser and its builder.

A linkage is ground pivots, one input (a crank or a linear input), joints placed
one at a time by closed-form dyads (:mod:`~mechsynth.kinematics.dyads`), the
links that hold the joints, and named design variables.  It is written in TOML
or JSON (the same tables) or built from Python (:class:`LinkageBuilder`, which
writes the same tables); it is parsed and validated, never executed.
:func:`~mechsynth.kinematics.compile.compile_linkage` turns it into a vectorised
program (solve order, mobility, placeability are checked there).

Conventions: angles absolute, from +x, counter-clockwise; "left of P → Q" is the
counter-clockwise side of the directed line (those of
:mod:`~mechsynth.kinematics.fourbar`).  Internally every angle is in radians.

The schema, element by element
------------------------------
A whole four-bar with a coupler point (``library/fourbar.toml``)::

    [linkage]
    name = "fourbar"                   # required: an identifier
    title = "Four-bar with a coupler point"
    source = "textbook / paper, or mechsynth"
    tracked = ["P"]                    # joints whose paths matter
    instant_centres = [["coupler", "ground"]]   # link pairs of interest (optional)
    input_range = [0, 360]             # the input's working range (optional;
                                       # a crank defaults to one turn)

    [units]                            # optional
    length = "m"                       # "m" (default), "mm", "cm", "in": a label only
    angle = "deg"                      # "rad" (default) | "deg": angle values, bounds and
                                       # literals in this file are converted to radians

    [variables]
    r1 = { kind = "length", bounds = [0.1, 4], default = 1.0 }
    x0 = { kind = "coordinate", bounds = [-5, 5], default = 0 }
    theta0 = { kind = "angle", bounds = [0, 360], default = 0 }
    sigma = { kind = "sign", value = 1 }

    [joints]
    A = { ground = ["x0", "y0"] }
    D = { ground = { from = "A", length = "r1", angle = "theta0" } }
    B = { crank = { pivot = "A", length = "r2" } }
    C = { rrr = { from = ["B", "D"], lengths = ["r3", "r4"], sign = "sigma" } }
    P = { rigid = { frame = ["B", "C"], coords = ["rcx", "rcy"] } }

    [links]
    ground = ["A", "D"]
    crank = ["A", "B"]
    coupler = ["B", "C", "P"]
    rocker = ["D", "C"]

``[variables]`` — every design variable the joints name.  Keys:

* ``kind`` (required): ``"length"`` (> 0), ``"coordinate"`` (any real; ground
  coordinates, frame coordinates of a rigid point), ``"angle"`` (radians inside,
  period 2π; *periodic* for an optimiser when its bounds span exactly one
  turn), ``"sign"`` (±1: a dyad's circuit; as a design variable in [−1, 1] its
  sign is taken, ``x >= 0`` → +1);
* ``bounds = [lo, hi]``: required for a design variable (a sign defaults to
  [−1, 1]); ``lo < hi``; a length's ``lo >= 0``;
* ``value = v``: fixes the variable (not a design column);
* ``default = v``: the working design's value (within the bounds);
* ``same_as = "other"``: the same column as another variable of the same kind
  (``l6 = { kind = "length", same_as = "l2" }``);
* ``description = "..."``.

Wherever a variable name may appear a literal number may too (``sign = 1``,
``angle = 0``, ``ground = [0, 0]``); lengths must be positive and signs ±1.

``[joints]`` — each joint is one table with exactly one element key:

* ground pivot: ``A = { ground = ["x0", "y0"] }`` (coordinates), or polar from
  another ground joint ``D = { ground = { from = "A", length = "r1", angle =
  "theta1" } }``: ``D = A + r1·e^{jθ1}``;
* crank input: ``B = { crank = { pivot = "A", length = "r2", phase = "phi" } }``:
  ``B = A + r2·e^{j(q + φ)}``, ``q`` the input angle, ``phase`` optional (0);
  the pivot is a ground joint;
* linear input: ``Q = { slider = { through = "O", angle = "alpha" } }``:
  ``Q = O + q·e^{jα}``, ``O`` a ground joint, ``q`` the input (a length);
* RRR dyad: ``C = { rrr = { from = ["B", "D"], lengths = ["r3", "r4"], sign =
  "sigma" } }``: ``|C − B| = r3``, ``|C − D| = r4``, sign +1 puts C left of
  B → D (default +1);
* RRP dyad: ``S = { rrp = { from = "B", length = "r3", line = { through = "O",
  angle = "alpha" }, sign = 1 } }``: S on the line at distance r3 from B; sign
  +1 takes the root further along the line's direction.  The line is either
  fixed in the ground (``through`` a ground joint, ``angle`` absolute) or
  carried by a moving link, ``line = { through = "O", along = "E" }`` (the line
  through two joints of one link, optionally ``angle = "beta"`` relative to
  O → E).  The line's link (its *guide*) must list S: that listing is a
  pin-in-slot contact;
* rigid point in a link's frame (origin J1, x axis J1 → J2), one of:
  ``P = { rigid = { frame = ["B", "C"], coords = ["u", "v"] } }``
  (``P = B + (u + j·v)·e_BC``),
  ``P = { rigid = { frame = ["B", "C"], polar = ["l", "phi"] } }``
  (length from B, angle from B → C),
  ``E = { rigid = { frame = ["B", "C"], triangle = ["a", "b"], sign = 1 } }``
  (``|E − B| = a``, ``|E − C| = b``, sign +1 left of B → C: a ternary link;
  its radicand is the triangle's existence margin).

``[links]`` — ``name = ["J1", "J2", ...]``: the joints each rigid link carries
(at least two).  The ground link is named ``ground`` and lists every ground
joint (and the joints that slide on ground lines).  A joint listed in k links is
k − 1 pin joints; mobility is Gruebler's count (checked by the compiler).

Errors
------
Every defect of a description is one :class:`LinkageError` (a ``ValueError``)
naming the element and what is wrong: what was found and what is allowed.
"""

from __future__ import annotations

import json
import math
import re
import tomllib
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from .compile import Program

__all__ = [
    "RRP",
    "RRR",
    "Crank",
    "Ground",
    "GroundPolar",
    "Joint",
    "Line",
    "Link",
    "Linkage",
    "LinkageBuilder",
    "LinkageError",
    "Rigid",
    "Slider",
    "Variable",
    "linkage_from_dict",
    "linkage_from_json",
    "linkage_from_toml",
    "read_linkage",
]


class LinkageError(ValueError):
    """A linkage description is malformed (one message: where, what, what is allowed)."""


#: a variable name or a literal number (radians for an angle).
Ref = str | float

VARIABLE_KINDS = ("length", "coordinate", "angle", "sign")
LENGTH_UNITS = ("m", "mm", "cm", "in")
ANGLE_UNITS = ("rad", "deg")
ELEMENTS = ("ground", "crank", "slider", "rrr", "rrp", "rigid")
TWO_PI = 2.0 * math.pi
_NAME = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")

# which variable kinds may fill a slot of each kind
_SLOT_ACCEPTS = {
    "length": ("length",),
    "coordinate": ("coordinate", "length"),
    "angle": ("angle",),
    "sign": ("sign",),
}


# --------------------------------------------------------------------- model
@dataclass(frozen=True)
class Variable:
    """A named design variable.

    Attributes
    ----------
    name : str
    kind : str
        ``"length"``, ``"coordinate"``, ``"angle"`` or ``"sign"``.
    bounds : (float, float) or None
        Default bounds (radians for an angle); None for a fixed or shared one.
    value : float or None
        The fixed value; None for a design variable.
    default : float or None
        The working design's value.
    same_as : str or None
        Another variable this one is the same column as.
    description : str
    """

    name: str
    kind: str
    bounds: tuple[float, float] | None = None
    value: float | None = None
    default: float | None = None
    same_as: str | None = None
    description: str = ""

    @property
    def fixed(self) -> bool:
        """True for a fixed variable (``value`` given)."""
        return self.value is not None

    @property
    def period(self) -> float | None:
        """2π for an angle, None otherwise."""
        return TWO_PI if self.kind == "angle" else None


@dataclass(frozen=True)
class Ground:
    """A ground pivot at coordinates ``(x, y)``."""

    x: Ref
    y: Ref


@dataclass(frozen=True)
class GroundPolar:
    """A ground pivot ``origin + length·e^{j·angle}`` (origin a ground joint)."""

    origin: str
    length: Ref
    angle: Ref


@dataclass(frozen=True)
class Crank:
    """The input crank: ``pivot + length·e^{j(q + phase)}`` (pivot a ground joint)."""

    pivot: str
    length: Ref
    phase: Ref = 0.0


@dataclass(frozen=True)
class Slider:
    """The linear input: ``through + q·e^{j·angle}`` (through a ground joint)."""

    through: str
    angle: Ref


@dataclass(frozen=True)
class RRR:
    """RRR dyad: at ``l1`` from ``p1`` and ``l2`` from ``p2``; sign +1 left of p1 → p2."""

    p1: str
    p2: str
    l1: Ref
    l2: Ref
    sign: Ref = 1.0


@dataclass(frozen=True)
class Line:
    """A line through joint ``through``: at absolute ``angle`` (fixed in ground) or
    along ``through → along`` (carried by a link), turned by ``angle`` if given."""

    through: str
    angle: Ref | None = None
    along: str | None = None


@dataclass(frozen=True)
class RRP:
    """RRP dyad: on ``line`` at distance ``length`` from ``origin``; sign +1 further along."""

    origin: str
    length: Ref
    line: Line
    sign: Ref = 1.0


@dataclass(frozen=True)
class Rigid:
    """A point fixed in the frame (J1, J1 → J2) of a link.

    ``form`` is ``"coords"`` (``a, b`` = u, v), ``"polar"`` (``a, b`` = length,
    angle) or ``"triangle"`` (``a, b`` = distances from J1 and J2, ``sign`` +1
    left of J1 → J2).
    """

    frame: tuple[str, str]
    form: str
    a: Ref
    b: Ref
    sign: Ref = 1.0


Placement = Ground | GroundPolar | Crank | Slider | RRR | RRP | Rigid


@dataclass(frozen=True)
class Joint:
    """A named joint and how it is placed."""

    name: str
    placement: Placement

    @property
    def element(self) -> str:
        """The element type: ``ground``, ``crank``, ``slider``, ``rrr``, ``rrp``, ``rigid``."""
        p = self.placement
        if isinstance(p, (Ground, GroundPolar)):
            return "ground"
        return {Crank: "crank", Slider: "slider", RRR: "rrr", RRP: "rrp", Rigid: "rigid"}[type(p)]

    @property
    def depends_on(self) -> tuple[str, ...]:
        """The joints this one is placed from."""
        p = self.placement
        if isinstance(p, Ground):
            return ()
        if isinstance(p, GroundPolar):
            return (p.origin,)
        if isinstance(p, Crank):
            return (p.pivot,)
        if isinstance(p, Slider):
            return (p.through,)
        if isinstance(p, RRR):
            return (p.p1, p.p2)
        if isinstance(p, RRP):
            extra = (p.line.along,) if p.line.along is not None else ()
            return (p.origin, p.line.through, *extra)
        return tuple(p.frame)

    def refs(self) -> list[tuple[str, str, Ref]]:
        """``(slot, slot kind, value)`` of every variable slot."""
        p = self.placement
        if isinstance(p, Ground):
            return [("ground[0]", "coordinate", p.x), ("ground[1]", "coordinate", p.y)]
        if isinstance(p, GroundPolar):
            return [("ground.length", "length", p.length), ("ground.angle", "angle", p.angle)]
        if isinstance(p, Crank):
            return [("crank.length", "length", p.length), ("crank.phase", "angle", p.phase)]
        if isinstance(p, Slider):
            return [("slider.angle", "angle", p.angle)]
        if isinstance(p, RRR):
            return [
                ("rrr.lengths[0]", "length", p.l1),
                ("rrr.lengths[1]", "length", p.l2),
                ("rrr.sign", "sign", p.sign),
            ]
        if isinstance(p, RRP):
            out: list[tuple[str, str, Ref]] = [
                ("rrp.length", "length", p.length),
                ("rrp.sign", "sign", p.sign),
            ]
            if p.line.angle is not None:
                out.append(("rrp.line.angle", "angle", p.line.angle))
            return out
        kinds = {
            "coords": ("coordinate", "coordinate"),
            "polar": ("length", "angle"),
            "triangle": ("length", "length"),
        }[p.form]
        out = [
            (f"rigid.{p.form}[0]", kinds[0], p.a),
            (f"rigid.{p.form}[1]", kinds[1], p.b),
        ]
        if p.form == "triangle":
            out.append(("rigid.sign", "sign", p.sign))
        return out


@dataclass(frozen=True)
class Link:
    """A rigid link and the joints it carries."""

    name: str
    joints: tuple[str, ...]


@dataclass(frozen=True)
class Linkage:
    """A validated linkage description (see the module docstring for the schema).

    Build one with :func:`linkage_from_dict`, :func:`linkage_from_toml`,
    :func:`linkage_from_json`, :func:`read_linkage` or :class:`LinkageBuilder`;
    constructing it directly validates it too.  Every angle is in radians.
    """

    name: str
    variables: tuple[Variable, ...]
    joints: tuple[Joint, ...]
    links: tuple[Link, ...]
    title: str = ""
    source: str = ""
    description: str = ""
    tracked: tuple[str, ...] = ()
    instant_centres: tuple[tuple[str, str], ...] = ()
    input_range: tuple[float, float] | None = None
    length_unit: str = "m"
    _index: dict[str, Any] = field(default_factory=dict, repr=False, compare=False)

    def __post_init__(self) -> None:
        _validate(self)

    # -- look-ups
    def variable(self, name: str) -> Variable:
        """The variable ``name``."""
        return self._index["variables"][name]

    def joint(self, name: str) -> Joint:
        """The joint ``name``."""
        return self._index["joints"][name]

    def link(self, name: str) -> Link:
        """The link ``name``."""
        return self._index["links"][name]

    @property
    def input(self) -> Joint:
        """The input joint (the crank or the slider)."""
        return next(j for j in self.joints if isinstance(j.placement, (Crank, Slider)))

    @property
    def ground_joints(self) -> tuple[str, ...]:
        """Names of the ground pivots, in declaration order."""
        return tuple(j.name for j in self.joints if j.element == "ground")

    def compile(self) -> Program:
        """Compile into a vectorised :class:`~mechsynth.kinematics.compile.Program`."""
        from .compile import compile_linkage

        return compile_linkage(self)

    # -- variations
    def with_variables(self, **changes: Mapping[str, Any]) -> Linkage:
        """A copy with some variables' fields replaced, e.g.
        ``lk.with_variables(sigma={"value": None, "bounds": (-1, 1), "default": 1})``."""
        known = self._index["variables"]
        for k in changes:
            if k not in known:
                raise LinkageError(f"variable {k!r} is not defined (defined: {_names(known)})")
        new = []
        for v in self.variables:
            if v.name in changes:
                ch = dict(changes[v.name])
                bad = [k for k in ch if k not in _VAR_FIELDS]
                if bad:
                    raise LinkageError(f"variable {v.name!r}: unknown key {bad[0]!r}; allowed "
                                       f"keys: {_names(_VAR_FIELDS)}")
                if ch.get("bounds") is not None:
                    ch["bounds"] = tuple(float(b) for b in ch["bounds"])
                v = replace(v, **ch)
            new.append(v)
        return replace(self, variables=tuple(new), _index={})

    def to_dict(self) -> dict[str, Any]:
        """The description as plain tables (angles in radians), e.g. for JSON.

        ``linkage_from_dict(lk.to_dict()) == lk``.
        """
        head: dict[str, Any] = {"name": self.name}
        for k in ("title", "source", "description"):
            if getattr(self, k):
                head[k] = getattr(self, k)
        if self.tracked:
            head["tracked"] = list(self.tracked)
        if self.instant_centres:
            head["instant_centres"] = [list(p) for p in self.instant_centres]
        if self.input_range is not None:
            head["input_range"] = list(self.input_range)
        return {
            "linkage": head,
            "units": {"length": self.length_unit, "angle": "rad"},
            "variables": {v.name: _variable_dict(v, drop_none=True) for v in self.variables},
            "joints": {j.name: _joint_dict(j) for j in self.joints},
            "links": {lk.name: list(lk.joints) for lk in self.links},
        }


_VAR_FIELDS = ("kind", "bounds", "value", "default", "same_as", "description")


def _variable_dict(v: Variable, drop_none: bool = False) -> dict[str, Any]:
    d: dict[str, Any] = {
        "kind": v.kind,
        "bounds": list(v.bounds) if v.bounds is not None else None,
        "value": v.value,
        "default": v.default,
        "same_as": v.same_as,
        "description": v.description,
    }
    if drop_none:
        d = {k: x for k, x in d.items() if x is not None and x != ""}
    return d


def _joint_dict(j: Joint) -> dict[str, Any]:
    p = j.placement
    if isinstance(p, Ground):
        return {"ground": [p.x, p.y]}
    if isinstance(p, GroundPolar):
        return {"ground": {"from": p.origin, "length": p.length, "angle": p.angle}}
    if isinstance(p, Crank):
        return {"crank": {"pivot": p.pivot, "length": p.length, "phase": p.phase}}
    if isinstance(p, Slider):
        return {"slider": {"through": p.through, "angle": p.angle}}
    if isinstance(p, RRR):
        return {"rrr": {"from": [p.p1, p.p2], "lengths": [p.l1, p.l2], "sign": p.sign}}
    if isinstance(p, RRP):
        line: dict[str, Any] = {"through": p.line.through}
        if p.line.along is not None:
            line["along"] = p.line.along
        if p.line.angle is not None:
            line["angle"] = p.line.angle
        return {"rrp": {"from": p.origin, "length": p.length, "line": line, "sign": p.sign}}
    d: dict[str, Any] = {"frame": list(p.frame), p.form: [p.a, p.b]}
    if p.form == "triangle":
        d["sign"] = p.sign
    return {"rigid": d}


# ------------------------------------------------------------------- parsing
def _names(d: Iterable[str]) -> str:
    names = list(d)
    return ", ".join(names) if names else "none"


def _typename(x: Any) -> str:
    if isinstance(x, bool):
        return "a boolean"
    if isinstance(x, (int, float)):
        return "a number"
    if isinstance(x, str):
        return "a string"
    if isinstance(x, Mapping):
        return "a table"
    if isinstance(x, (list, tuple)):
        return "a list"
    return type(x).__name__


def _keys(where: str, d: Any, allowed: Iterable[str], required: Iterable[str] = ()) -> Mapping:
    allowed = tuple(allowed)
    if not isinstance(d, Mapping):
        raise LinkageError(f"{where}: expected a table with keys {_names(allowed)}, "
                           f"found {_typename(d)} ({d!r})")
    for k in d:
        if not isinstance(k, str) or k not in allowed:
            raise LinkageError(f"{where}: unknown key {k!r}; allowed keys: {_names(allowed)}")
    for k in required:
        if k not in d:
            raise LinkageError(f"{where}: missing required key {k!r}")
    return d


def _name(where: str, x: Any, what: str = "a name") -> str:
    if not isinstance(x, str) or not _NAME.match(x):
        raise LinkageError(f"{where}: expected {what} (an identifier: letters, digits, '_', "
                           f"not starting with a digit), found {x!r}")
    return x


def _number(where: str, x: Any) -> float:
    if isinstance(x, bool) or not isinstance(x, (int, float)):
        raise LinkageError(f"{where}: expected a number, found {_typename(x)} ({x!r})")
    v = float(x)
    if not math.isfinite(v):
        raise LinkageError(f"{where}: expected a finite number, found {x!r}")
    return v


def _text(where: str, x: Any) -> str:
    if not isinstance(x, str):
        raise LinkageError(f"{where}: expected a string, found {_typename(x)} ({x!r})")
    return x


def _pair(where: str, x: Any, what: str) -> tuple[Any, Any]:
    if not isinstance(x, (list, tuple)) or len(x) != 2:
        raise LinkageError(f"{where}: expected a list of two {what}, found {x!r}")
    return x[0], x[1]


def _ref(where: str, x: Any, slot: str, scale: float) -> Ref:
    """A slot value: a variable name, or a literal number (angles scaled to radians)."""
    if isinstance(x, str):
        return _name(where, x, "a variable name or a number")
    v = _number(where, x) if not isinstance(x, str) else x
    return v * scale if slot == "angle" else v


def linkage_from_dict(data: Mapping[str, Any]) -> Linkage:
    """Parse and validate a description given as plain tables (TOML / JSON shape).

    Raises
    ------
    LinkageError
        On any defect (the message names the element and what is allowed).
    """
    top = _keys("description", data, ("linkage", "units", "variables", "joints", "links"),
                ("linkage", "variables", "joints", "links"))
    head = _keys("[linkage]", top["linkage"],
                 ("name", "title", "source", "description", "tracked", "instant_centres",
                  "input_range"), ("name",))
    units = _keys("[units]", top.get("units", {}), ("length", "angle"))
    length_unit = _text("[units].length", units.get("length", "m"))
    if length_unit not in LENGTH_UNITS:
        raise LinkageError(f"[units].length: unknown unit {length_unit!r}; "
                           f"allowed: {_names(LENGTH_UNITS)}")
    angle_unit = _text("[units].angle", units.get("angle", "rad"))
    if angle_unit not in ANGLE_UNITS:
        raise LinkageError(f"[units].angle: unknown unit {angle_unit!r}; "
                           f"allowed: {_names(ANGLE_UNITS)}")
    scale = math.pi / 180.0 if angle_unit == "deg" else 1.0

    name = _name("[linkage].name", head["name"])
    tracked = head.get("tracked", [])
    if not isinstance(tracked, (list, tuple)):
        raise LinkageError(f"[linkage].tracked: expected a list of joint names, found {tracked!r}")
    tracked_t = tuple(_name(f"[linkage].tracked[{i}]", t, "a joint name")
                      for i, t in enumerate(tracked))
    ics = head.get("instant_centres", [])
    if not isinstance(ics, (list, tuple)):
        raise LinkageError("[linkage].instant_centres: expected a list of [link, link] pairs, "
                           f"found {ics!r}")
    ic_t = []
    for i, pair in enumerate(ics):
        a, b = _pair(f"[linkage].instant_centres[{i}]", pair, "link names")
        ic_t.append((_name(f"[linkage].instant_centres[{i}]", a, "a link name"),
                     _name(f"[linkage].instant_centres[{i}]", b, "a link name")))

    # variables
    vtab = top["variables"]
    if not isinstance(vtab, Mapping):
        raise LinkageError(f"[variables]: expected a table of variables, found {_typename(vtab)}")
    variables = []
    for vname, spec in vtab.items():
        where = f"variable {vname!r}"
        _name(where, vname)
        spec = _keys(where, spec, _VAR_FIELDS, ("kind",))
        kind = _text(f"{where}: kind", spec["kind"])
        if kind not in VARIABLE_KINDS:
            raise LinkageError(f"{where}: unknown kind {kind!r}; allowed kinds: "
                               f"{_names(VARIABLE_KINDS)}")
        vs = scale if kind == "angle" else 1.0
        bounds = None
        if "bounds" in spec:
            lo, hi = _pair(f"{where}: bounds", spec["bounds"], "numbers [lo, hi]")
            bounds = (_number(f"{where}: bounds[0]", lo) * vs,
                      _number(f"{where}: bounds[1]", hi) * vs)
        value = _number(f"{where}: value", spec["value"]) * vs if "value" in spec else None
        default = (_number(f"{where}: default", spec["default"]) * vs
                   if "default" in spec else None)
        same = _name(f"{where}: same_as", spec["same_as"], "a variable name") \
            if "same_as" in spec else None
        desc = _text(f"{where}: description", spec.get("description", ""))
        variables.append(Variable(vname, kind, bounds, value, default, same, desc))

    # joints
    jtab = top["joints"]
    if not isinstance(jtab, Mapping):
        raise LinkageError(f"[joints]: expected a table of joints, found {_typename(jtab)}")
    joints = [_parse_joint(jname, spec, scale) for jname, spec in jtab.items()]

    # links
    ltab = top["links"]
    if not isinstance(ltab, Mapping):
        raise LinkageError(f"[links]: expected a table of links, found {_typename(ltab)}")
    links = []
    for lname, members in ltab.items():
        where = f"link {lname!r}"
        _name(where, lname)
        if not isinstance(members, (list, tuple)):
            raise LinkageError(f"{where}: expected a list of joint names, found {members!r}")
        links.append(Link(lname, tuple(_name(f"{where}[{i}]", m, "a joint name")
                                       for i, m in enumerate(members))))

    input_range = None
    if "input_range" in head:
        lo, hi = _pair("[linkage].input_range", head["input_range"], "numbers [lo, hi]")
        lo = _number("[linkage].input_range[0]", lo)
        hi = _number("[linkage].input_range[1]", hi)
        is_crank = any(isinstance(j.placement, Crank) for j in joints)
        s = scale if is_crank else 1.0
        input_range = (lo * s, hi * s)

    return Linkage(
        name=name,
        variables=tuple(variables),
        joints=tuple(joints),
        links=tuple(links),
        title=_text("[linkage].title", head.get("title", "")),
        source=_text("[linkage].source", head.get("source", "")),
        description=_text("[linkage].description", head.get("description", "")),
        tracked=tracked_t,
        instant_centres=tuple(ic_t),
        input_range=input_range,
        length_unit=length_unit,
    )


def _parse_joint(jname: Any, spec: Any, scale: float) -> Joint:
    where = f"joint {jname!r}"
    _name(where, jname)
    if not isinstance(spec, Mapping) or len(spec) != 1:
        found = _names(map(str, spec)) if isinstance(spec, Mapping) else _typename(spec)
        raise LinkageError(f"{where}: expected a table with exactly one element key "
                           f"(one of {_names(ELEMENTS)}), found {found}")
    (elem, body), = spec.items()
    if elem not in ELEMENTS:
        raise LinkageError(f"{where}: unknown element type {elem!r}; allowed element types: "
                           f"{_names(ELEMENTS)}")
    w = f"{where} ({elem})"

    def ref(key: str, x: Any, slot: str) -> Ref:
        return _ref(f"{w}: {key}", x, slot, scale)

    if elem == "ground":
        if isinstance(body, (list, tuple)):
            x, y = _pair(w, body, "coordinates [x, y]")
            return Joint(jname, Ground(ref("ground[0]", x, "coordinate"),
                                       ref("ground[1]", y, "coordinate")))
        b = _keys(w, body, ("from", "length", "angle"), ("from", "length", "angle"))
        return Joint(jname, GroundPolar(_name(f"{w}: from", b["from"], "a joint name"),
                                        ref("length", b["length"], "length"),
                                        ref("angle", b["angle"], "angle")))
    if elem == "crank":
        b = _keys(w, body, ("pivot", "length", "phase"), ("pivot", "length"))
        return Joint(jname, Crank(_name(f"{w}: pivot", b["pivot"], "a joint name"),
                                  ref("length", b["length"], "length"),
                                  ref("phase", b.get("phase", 0.0), "angle")))
    if elem == "slider":
        b = _keys(w, body, ("through", "angle"), ("through", "angle"))
        return Joint(jname, Slider(_name(f"{w}: through", b["through"], "a joint name"),
                                   ref("angle", b["angle"], "angle")))
    if elem == "rrr":
        b = _keys(w, body, ("from", "lengths", "sign"), ("from", "lengths"))
        p1, p2 = _pair(f"{w}: from", b["from"], "joint names")
        l1, l2 = _pair(f"{w}: lengths", b["lengths"], "lengths (variable names or numbers)")
        return Joint(jname, RRR(_name(f"{w}: from[0]", p1, "a joint name"),
                                _name(f"{w}: from[1]", p2, "a joint name"),
                                ref("lengths[0]", l1, "length"), ref("lengths[1]", l2, "length"),
                                ref("sign", b.get("sign", 1.0), "sign")))
    if elem == "rrp":
        b = _keys(w, body, ("from", "length", "line", "sign"), ("from", "length", "line"))
        ln = _keys(f"{w}: line", b["line"], ("through", "angle", "along"), ("through",))
        if ("angle" not in ln) and ("along" not in ln):
            raise LinkageError(f"{w}: line needs 'angle' (a line fixed in the ground) or "
                               "'along' (the line through two joints of a link); found neither")
        line = Line(_name(f"{w}: line.through", ln["through"], "a joint name"),
                    ref("line.angle", ln["angle"], "angle") if "angle" in ln else None,
                    _name(f"{w}: line.along", ln["along"], "a joint name")
                    if "along" in ln else None)
        return Joint(jname, RRP(_name(f"{w}: from", b["from"], "a joint name"),
                                ref("length", b["length"], "length"), line,
                                ref("sign", b.get("sign", 1.0), "sign")))
    forms = ("coords", "polar", "triangle")
    b = _keys(w, body, ("frame", "sign", *forms), ("frame",))
    given = [f for f in forms if f in b]
    if len(given) != 1:
        raise LinkageError(f"{w}: expected exactly one of {_names(forms)}, found "
                           f"{_names(given) if given else 'none'}")
    form = given[0]
    if "sign" in b and form != "triangle":
        raise LinkageError(f"{w}: 'sign' belongs to a triangle point only, found with {form!r}")
    f1, f2 = _pair(f"{w}: frame", b["frame"], "joint names")
    a, c = _pair(f"{w}: {form}", b[form], "values")
    kinds = {"coords": ("coordinate", "coordinate"), "polar": ("length", "angle"),
             "triangle": ("length", "length")}[form]
    return Joint(jname, Rigid((_name(f"{w}: frame[0]", f1, "a joint name"),
                               _name(f"{w}: frame[1]", f2, "a joint name")), form,
                              ref(f"{form}[0]", a, kinds[0]), ref(f"{form}[1]", c, kinds[1]),
                              ref("sign", b.get("sign", 1.0), "sign")))


def linkage_from_toml(text: str) -> Linkage:
    """Parse a description from TOML text."""
    if not isinstance(text, str):
        raise LinkageError(f"TOML: expected text, found {_typename(text)}")
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        msg = str(e)
        if "overwrite" in msg.lower():
            msg = f"duplicated name ({msg})"
        raise LinkageError(f"TOML: {msg}") from None
    return linkage_from_dict(data)


def linkage_from_json(text: str) -> Linkage:
    """Parse a description from JSON text (same tables as TOML; duplicated keys are errors)."""

    def pairs(items: list[tuple[str, Any]]) -> dict[str, Any]:
        out: dict[str, Any] = {}
        for k, v in items:
            if k in out:
                raise LinkageError(f"JSON: duplicated name {k!r}")
            out[k] = v
        return out

    if not isinstance(text, str):
        raise LinkageError(f"JSON: expected text, found {_typename(text)}")
    try:
        data = json.loads(text, object_pairs_hook=pairs)
    except json.JSONDecodeError as e:
        raise LinkageError(f"JSON: {e}") from None
    return linkage_from_dict(data)


def read_linkage(path: str | Path) -> Linkage:
    """Read a description from a ``.toml`` or ``.json`` file."""
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except OSError as e:
        raise LinkageError(f"{p}: cannot read the file ({e.strerror})") from None
    try:
        if p.suffix.lower() == ".json":
            return linkage_from_json(text)
        return linkage_from_toml(text)
    except LinkageError as e:
        raise LinkageError(f"{p}: {e}") from None


# ---------------------------------------------------------------- validation
def _validate(lk: Linkage) -> None:
    """Names, references, kinds and values (placeability and mobility: the compiler)."""
    _name("[linkage].name", lk.name)
    # variables
    vars_: dict[str, Variable] = {}
    for v in lk.variables:
        where = f"variable {v.name!r}"
        _name(where, v.name)
        if v.name in vars_:
            raise LinkageError(f"{where}: duplicated name (a variable is defined once)")
        vars_[v.name] = v
        _check_variable(v)
    for v in lk.variables:
        if v.same_as is not None:
            where = f"variable {v.name!r}"
            t = vars_.get(v.same_as)
            if t is None:
                raise LinkageError(f"{where}: same_as {v.same_as!r} is not a defined variable "
                                   f"(defined: {_names(vars_)})")
            if t.same_as is not None or t.name == v.name:
                raise LinkageError(f"{where}: same_as {v.same_as!r} is itself shared; "
                                   "same_as must name a variable with its own value or bounds")
            if t.kind != v.kind:
                raise LinkageError(f"{where}: same_as {t.name!r} is of kind {t.kind!r}, this "
                                   f"one of kind {v.kind!r}; a shared variable has one kind")
    # joints
    joints: dict[str, Joint] = {}
    for j in lk.joints:
        where = f"joint {j.name!r}"
        _name(where, j.name)
        if j.name in joints:
            raise LinkageError(f"{where}: duplicated name (a joint is defined once)")
        if j.name in vars_:
            raise LinkageError(f"{where}: duplicated name: {j.name!r} is also a variable; "
                               "joints and variables need distinct names")
        joints[j.name] = j
    used: set[str] = set()
    n_inputs = []
    for j in lk.joints:
        w = f"joint {j.name!r} ({j.element})"
        p = j.placement
        for dep in j.depends_on:
            if dep not in joints:
                raise LinkageError(f"{w}: references joint {dep!r}, which is not defined "
                                   f"(defined joints: {_names(joints)})")
            if dep == j.name:
                raise LinkageError(f"{w}: is placed from itself")
        if isinstance(p, Rigid):
            if p.form not in ("coords", "polar", "triangle"):
                raise LinkageError(f"{w}: unknown rigid form {p.form!r}; allowed: coords, "
                                   "polar, triangle")
            if p.frame[0] == p.frame[1]:
                raise LinkageError(f"{w}: frame needs two different joints, found "
                                   f"{list(p.frame)}")
        if isinstance(p, RRR) and p.p1 == p.p2:
            raise LinkageError(f"{w}: from needs two different joints, found {[p.p1, p.p2]}")
        if isinstance(p, GroundPolar) and joints[p.origin].element != "ground":
            raise LinkageError(f"{w}: from {p.origin!r} is a {joints[p.origin].element} joint; "
                               "a ground pivot is placed from another ground pivot")
        if isinstance(p, Crank) and joints[p.pivot].element != "ground":
            raise LinkageError(f"{w}: pivot {p.pivot!r} is a {joints[p.pivot].element} joint; "
                               "the input crank turns about a ground pivot")
        if isinstance(p, Slider) and joints[p.through].element != "ground":
            raise LinkageError(f"{w}: through {p.through!r} is a "
                               f"{joints[p.through].element} joint; the linear input slides "
                               "on a line through a ground joint")
        if isinstance(p, RRP):
            ln = p.line
            if ln.along is None and joints[ln.through].element != "ground":
                raise LinkageError(f"{w}: line.through {ln.through!r} is a "
                                   f"{joints[ln.through].element} joint; a line given by an "
                                   "absolute angle is fixed in the ground (through a ground "
                                   "joint); a line carried by a link needs 'along'")
            if ln.along == ln.through:
                raise LinkageError(f"{w}: line.along must differ from line.through")
        if isinstance(p, (Crank, Slider)):
            n_inputs.append(j.name)
        for slot, kind, val in j.refs():
            used.add(_check_ref(w, slot, kind, val, vars_))
    if len(n_inputs) != 1:
        raise LinkageError(
            f"[joints]: a linkage has exactly one input (a crank or a slider), found "
            f"{len(n_inputs)}" + (f": {_names(n_inputs)}" if n_inputs else ""))
    for v in lk.variables:
        if v.same_as is not None and v.name in used:
            used.add(v.same_as)
    unused = [v.name for v in lk.variables if v.name not in used]
    if unused:
        raise LinkageError(f"variable {unused[0]!r}: is declared but no joint uses it "
                           f"(unused: {_names(unused)})")
    # links
    links: dict[str, Link] = {}
    listed: set[str] = set()
    for lnk in lk.links:
        where = f"link {lnk.name!r}"
        _name(where, lnk.name)
        if lnk.name in links:
            raise LinkageError(f"{where}: duplicated name (a link is defined once)")
        links[lnk.name] = lnk
        if len(lnk.joints) < 2:
            raise LinkageError(f"{where}: lists {len(lnk.joints)} joint(s) "
                               f"({_names(lnk.joints)}); a link carries at least two")
        seen: set[str] = set()
        for m in lnk.joints:
            if m not in joints:
                raise LinkageError(f"{where}: lists joint {m!r}, which is not defined "
                                   f"(defined joints: {_names(joints)})")
            if m in seen:
                raise LinkageError(f"{where}: lists joint {m!r} twice (duplicated name)")
            seen.add(m)
        listed |= seen
    if "ground" not in links:
        raise LinkageError(f"[links]: no link named 'ground' (the frame); found links: "
                           f"{_names(links)}")
    g = set(links["ground"].joints)
    for j in lk.joints:
        if j.element == "ground" and j.name not in g:
            raise LinkageError(f"joint {j.name!r} (ground): is a ground pivot but link 'ground' "
                               f"does not list it (it lists {_names(links['ground'].joints)})")
        if j.name not in listed:
            raise LinkageError(f"joint {j.name!r} ({j.element}): no link lists it; every joint "
                               "belongs to at least one link")
    for m in links["ground"].joints:
        e = joints[m].element
        p = joints[m].placement
        slides = isinstance(p, Slider) or (isinstance(p, RRP) and p.line.along is None)
        if e != "ground" and not slides:
            raise LinkageError(f"link 'ground': lists {m!r}, a {e} joint; the ground link "
                               "carries ground pivots and joints sliding on ground lines only")
    seen_t: set[str] = set()
    for t in lk.tracked:
        if t not in joints:
            raise LinkageError(f"[linkage].tracked: {t!r} is not a defined joint "
                               f"(defined joints: {_names(joints)})")
        if t in seen_t:
            raise LinkageError(f"[linkage].tracked: {t!r} is listed twice (duplicated name)")
        seen_t.add(t)
    for a, b in lk.instant_centres:
        for x in (a, b):
            if x not in links:
                raise LinkageError(f"[linkage].instant_centres: {x!r} is not a defined link "
                                   f"(defined links: {_names(links)})")
        if a == b:
            raise LinkageError(f"[linkage].instant_centres: a pair needs two different links, "
                               f"found [{a!r}, {b!r}]")
    if lk.input_range is not None:
        lo, hi = lk.input_range
        if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
            raise LinkageError(f"[linkage].input_range: expected [lo, hi] with lo < hi, found "
                               f"{list(lk.input_range)}")
    if lk.length_unit not in LENGTH_UNITS:
        raise LinkageError(f"[units].length: unknown unit {lk.length_unit!r}; allowed: "
                           f"{_names(LENGTH_UNITS)}")
    object.__setattr__(lk, "_index", {"variables": vars_, "joints": joints, "links": links})


def _check_variable(v: Variable) -> None:
    where = f"variable {v.name!r}"
    if v.kind not in VARIABLE_KINDS:
        raise LinkageError(f"{where}: unknown kind {v.kind!r}; allowed kinds: "
                           f"{_names(VARIABLE_KINDS)}")
    for k in ("value", "default"):
        x = getattr(v, k)
        if x is not None and (isinstance(x, bool) or not isinstance(x, (int, float))
                              or not math.isfinite(x)):
            raise LinkageError(f"{where}: {k} must be a finite number, found {x!r}")
    if v.same_as is not None:
        extra = [k for k in ("bounds", "value", "default") if getattr(v, k) is not None]
        if extra:
            raise LinkageError(f"{where}: a shared variable (same_as {v.same_as!r}) takes "
                               f"everything from it; found {_names(extra)} as well")
        return
    if v.value is not None and (v.bounds is not None or v.default is not None):
        raise LinkageError(f"{where}: a fixed variable (value = {v.value}) has no bounds or "
                           "default; give either value, or bounds (and a default)")
    bounds = v.bounds
    if v.value is None and bounds is None:
        if v.kind == "sign":
            bounds = (-1.0, 1.0)
            object.__setattr__(v, "bounds", bounds)
        else:
            raise LinkageError(f"{where}: a design variable needs bounds = [lo, hi] (or "
                               "value = v to fix it)")
    if bounds is not None:
        if (not isinstance(bounds, tuple) or len(bounds) != 2
                or not all(isinstance(b, (int, float)) and not isinstance(b, bool)
                           and math.isfinite(b) for b in bounds)):
            raise LinkageError(f"{where}: bounds must be two finite numbers [lo, hi], "
                               f"found {bounds!r}")
        lo, hi = bounds
        if not lo < hi:
            raise LinkageError(f"{where}: bounds need lo < hi, found [{lo}, {hi}]")
        if v.kind == "length" and lo < 0:
            raise LinkageError(f"{where}: a length's bounds must be >= 0, found [{lo}, {hi}]")
        if v.default is not None and not lo <= v.default <= hi:
            raise LinkageError(f"{where}: default {v.default} lies outside the bounds "
                               f"[{lo}, {hi}]")
    if v.kind == "length":
        if v.value is not None and v.value <= 0:
            raise LinkageError(f"{where}: a fixed length must be positive, found {v.value}")
        if v.default is not None and v.default <= 0:
            raise LinkageError(f"{where}: a length's default must be positive, found "
                               f"{v.default}")
    if v.kind == "sign":
        if v.value is not None and v.value not in (1.0, -1.0):
            raise LinkageError(f"{where}: a fixed sign must be +1 or -1, found {v.value}")
        if v.default is not None and v.default == 0:
            raise LinkageError(f"{where}: a sign's default must be nonzero (its sign is "
                               "taken), found 0")


def _check_ref(where: str, slot: str, kind: str, val: Ref, vars_: Mapping[str, Variable]) -> str:
    """Check one slot; return the variable name it uses ('' for a literal)."""
    if isinstance(val, str):
        v = vars_.get(val)
        if v is None:
            raise LinkageError(f"{where}: {slot} = {val!r} is not a defined variable "
                               f"(defined: {_names(vars_)})")
        if v.kind not in _SLOT_ACCEPTS[kind]:
            raise LinkageError(f"{where}: {slot} = {val!r} is a variable of kind {v.kind!r}; "
                               f"this slot takes {' or '.join(_SLOT_ACCEPTS[kind])}")
        return val
    if isinstance(val, bool) or not isinstance(val, (int, float)) or not math.isfinite(val):
        raise LinkageError(f"{where}: {slot} must be a variable name or a finite number, "
                           f"found {val!r}")
    if kind == "length" and val <= 0:
        raise LinkageError(f"{where}: {slot} = {val} is a non-positive fixed length; "
                           "lengths must be > 0")
    if kind == "sign" and val not in (1.0, -1.0):
        raise LinkageError(f"{where}: {slot} = {val} is not a sign; allowed: 1 or -1")
    return ""


# -------------------------------------------------------------------- builder
class LinkageBuilder:
    """Build a description from Python; it writes the same tables as a TOML file.

    Examples
    --------
    >>> lk = (LinkageBuilder("fourbar", tracked=["P"])
    ...       .variable("r1", "length", bounds=(0.1, 4), default=1.0) ...
    ...       .ground("A", 0.0, 0.0)
    ...       .ground_polar("D", "A", "r1", 0.0)
    ...       .crank("B", "A", "r2")
    ...       .rrr("C", ("B", "D"), ("r3", "r4"), sign=1)
    ...       .coords("P", ("B", "C"), ("u", "v"))
    ...       .link("ground", "A", "D").link("crank", "A", "B")
    ...       .link("coupler", "B", "C", "P").link("rocker", "D", "C")
    ...       .build())  # doctest: +SKIP

    Angles are in radians unless ``angle_unit="deg"``.  :meth:`build` raises
    :class:`LinkageError` for a duplicated name or any defect of the whole.
    """

    def __init__(self, name: str, *, title: str = "", source: str = "",
                 description: str = "", tracked: Iterable[str] = (),
                 instant_centres: Iterable[tuple[str, str]] = (),
                 input_range: tuple[float, float] | None = None,
                 length_unit: str = "m", angle_unit: str = "rad") -> None:
        head: dict[str, Any] = {"name": name, "title": title, "source": source,
                                "description": description, "tracked": list(tracked),
                                "instant_centres": [list(p) for p in instant_centres]}
        if input_range is not None:
            head["input_range"] = list(input_range)
        self._d: dict[str, Any] = {"linkage": head,
                                   "units": {"length": length_unit, "angle": angle_unit},
                                   "variables": {}, "joints": {}, "links": {}}

    def _put(self, table: str, name: str, value: Any) -> LinkageBuilder:
        if name in self._d[table]:
            what = {"variables": "variable", "joints": "joint", "links": "link"}[table]
            raise LinkageError(f"{what} {name!r}: duplicated name (defined once only)")
        self._d[table][name] = value
        return self

    def variable(self, name: str, kind: str, *, bounds: tuple[float, float] | None = None,
                 value: float | None = None, default: float | None = None,
                 same_as: str | None = None, description: str = "") -> LinkageBuilder:
        """Declare a variable (see ``[variables]``)."""
        spec: dict[str, Any] = {"kind": kind}
        for k, x in (("bounds", bounds), ("value", value), ("default", default),
                     ("same_as", same_as)):
            if x is not None:
                spec[k] = list(x) if k == "bounds" else x
        if description:
            spec["description"] = description
        return self._put("variables", name, spec)

    def ground(self, name: str, x: Ref, y: Ref) -> LinkageBuilder:
        """A ground pivot at ``(x, y)``."""
        return self._put("joints", name, {"ground": [x, y]})

    def ground_polar(self, name: str, origin: str, length: Ref, angle: Ref) -> LinkageBuilder:
        """A ground pivot ``origin + length·e^{j·angle}``."""
        return self._put("joints", name,
                         {"ground": {"from": origin, "length": length, "angle": angle}})

    def crank(self, name: str, pivot: str, length: Ref, phase: Ref = 0.0) -> LinkageBuilder:
        """The input crank."""
        return self._put("joints", name,
                         {"crank": {"pivot": pivot, "length": length, "phase": phase}})

    def slider(self, name: str, through: str, angle: Ref) -> LinkageBuilder:
        """The linear input."""
        return self._put("joints", name, {"slider": {"through": through, "angle": angle}})

    def rrr(self, name: str, parents: tuple[str, str], lengths: tuple[Ref, Ref],
            sign: Ref = 1.0) -> LinkageBuilder:
        """An RRR dyad."""
        return self._put("joints", name, {"rrr": {"from": list(parents),
                                                  "lengths": list(lengths), "sign": sign}})

    def rrp(self, name: str, origin: str, length: Ref, *, through: str,
            angle: Ref | None = None, along: str | None = None,
            sign: Ref = 1.0) -> LinkageBuilder:
        """An RRP dyad on the line through ``through`` (``angle`` and/or ``along``)."""
        line: dict[str, Any] = {"through": through}
        if angle is not None:
            line["angle"] = angle
        if along is not None:
            line["along"] = along
        return self._put("joints", name, {"rrp": {"from": origin, "length": length,
                                                  "line": line, "sign": sign}})

    def coords(self, name: str, frame: tuple[str, str], uv: tuple[Ref, Ref]) -> LinkageBuilder:
        """A rigid point by frame coordinates."""
        return self._put("joints", name, {"rigid": {"frame": list(frame), "coords": list(uv)}})

    def polar(self, name: str, frame: tuple[str, str], length: Ref,
              angle: Ref) -> LinkageBuilder:
        """A rigid point by length and angle from the frame's first joint."""
        return self._put("joints", name,
                         {"rigid": {"frame": list(frame), "polar": [length, angle]}})

    def triangle(self, name: str, frame: tuple[str, str], sides: tuple[Ref, Ref],
                 sign: Ref = 1.0) -> LinkageBuilder:
        """A rigid point as the third vertex of a ternary link."""
        return self._put("joints", name, {"rigid": {"frame": list(frame),
                                                    "triangle": list(sides), "sign": sign}})

    def link(self, name: str, *joints: str) -> LinkageBuilder:
        """A link carrying ``joints``."""
        return self._put("links", name, list(joints))

    def to_dict(self) -> dict[str, Any]:
        """The tables written so far."""
        return json.loads(json.dumps(self._d))

    def build(self) -> Linkage:
        """Parse and validate the tables into a :class:`Linkage`."""
        return linkage_from_dict(self._d)
