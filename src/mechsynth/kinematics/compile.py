"""Compile a :class:`~mechsynth.kinematics.linkage.Linkage` into a vectorised program.

:func:`compile_linkage` runs once per description: it checks that every link is
rigid under its joints' placements, orders the placements (a topological order
of their dependencies), checks the mobility by Gruebler's count and returns a
:class:`Program`.  A program evaluates whole populations at once::

    program = compile_linkage(linkage)          # or linkage.compile()
    motion = program(X, q)                      # X (n, d), q (n, p) or (p,)
    motion.x["C"], motion.point("P")            # (n, p)
    motion.radicand["C"], motion.assembled      # assembly margins
    motion.transmission_angle("C"), motion.link_angle("coupler")
    motion.velocity("P"), motion.angular_velocity("coupler")
    motion.instant_centre("coupler")            # relative to the ground
    bound = program.bind(X); bound(q1); bound(q2)   # the same designs at many inputs

Inside, arrays are laid out (positions, designs) with the designs on the
contiguous axis (per-design constants broadcast along long inner loops); every
output is a (designs, positions) view of them.  Nothing loops over designs or
positions in Python: one Python loop runs over the placement steps.  Work that
depends on the designs only (ground joints, per-design constants of each
placement) is done once per bound design set (:meth:`Program.bind`), the rest
per call, with the same operations either way (bit-identical results).  Velocities,
transmission and link angles and instant centres are computed only when asked
for, from the stored positions.  No warning escapes: non-assembled positions are
NaN with a negative radicand, singular velocities inf/NaN.

Gruebler's count: ``M = 3(n − 1) − 2·j1 − j_slot`` with ``n`` the links, a joint
listed in ``k`` links counting ``k − 1`` pin joints, except that the listing of
an RRP joint (or the linear input) in its guide link is a pin-in-slot contact
(one DOF) instead of a pin (two).  A program needs ``M = 1`` and one input.
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import dyads
from .linkage import (
    RRP,
    RRR,
    Crank,
    Ground,
    GroundPolar,
    Joint,
    Linkage,
    LinkageError,
    Ref,
    Rigid,
    Slider,
)
from .loops import cos_sin

__all__ = ["BoundProgram", "Motion", "Program", "ProgramVariable", "compile_linkage"]

FloatArray = NDArray[np.float64]
_QUIET = {"invalid": "ignore", "divide": "ignore", "over": "ignore"}


@dataclass(frozen=True)
class ProgramVariable:
    """A variable as the program sees it.

    Attributes
    ----------
    name, kind : str
    lower, upper : float or None
        Default bounds (None for a fixed or shared variable).
    value : float or None
        The fixed value, or None.
    default : float or None
        The working design's value.
    period : float or None
        2π for an angle.
    column : int or None
        Its column of ``X`` (a shared variable has its target's column; a fixed
        one None).
    same_as : str or None
    """

    name: str
    kind: str
    lower: float | None
    upper: float | None
    value: float | None
    default: float | None
    period: float | None
    column: int | None
    same_as: str | None


# ---------------------------------------------------------------- call state
class _State:
    """Positions (x, y), radicands and step data of one evaluation, layout (p, n).

    A bound design set (:meth:`Program.bind`) holds one with ``q = None``: the
    design columns, every *static* joint (placed from ground joints only) and each
    moving step's per-design constants (``const``); :meth:`fork` gives the state of
    one call at inputs ``q``, sharing those.
    """

    __slots__ = ("aux", "const", "n", "p", "placed", "pos", "q", "rad", "shape", "vals", "vel")

    def __init__(self, vals: list[Any], n: int) -> None:
        self.vals = vals
        self.q: Any = None
        self.n = n
        self.p = 0
        self.shape: tuple[int, int] = (0, n)
        self.pos: dict[str, tuple[Any, Any]] = {}
        self.rad: dict[str, Any] = {}
        self.aux: dict[str, Any] = {}
        self.const: dict[str, Any] = {}
        self.vel: dict[str, tuple[Any, Any] | None] | None = None
        #: the compiled loop's arrays (xy (J, 2, p, n), rad (R, p, n), table) where it placed
        self.placed: tuple[Any, Any, Any] | None = None

    def fork(self, q: FloatArray, p: int) -> _State:
        st = _State.__new__(_State)
        st.vals = self.vals
        st.q = q
        st.n = self.n
        st.p = p
        st.shape = (p, self.n)
        st.pos = dict(self.pos)
        st.rad = dict(self.rad)
        st.aux = dict(self.aux)
        st.const = self.const
        st.vel = None
        st.placed = None
        return st

    def val(self, ref: tuple[int, Any]) -> Any:
        return ref[1] if ref[0] == 0 else self.vals[ref[1]]


class _Step:
    """One placement.  A *static* step (every joint it reads is static, i.e. placed
    from ground joints only) is placed once per bound design set by :meth:`prepare`;
    a moving one stores its per-design constants there and is placed per call by
    :meth:`place`."""

    name: str
    static: bool = False

    def prepare(self, st: _State) -> None:
        """Per-design work (a static step: the whole placement)."""
        if self.static:
            self.place(st)

    def place(self, st: _State) -> None:  # pragma: no cover - interface
        raise NotImplementedError

    def velocity(self, st: _State, vel: dict[str, Any]) -> None:
        vel[self.name] = None


def _ref_f(st: _State, ref: tuple[int, Any]) -> Any:
    v = st.val(ref)
    return v if isinstance(v, float) else np.asarray(v, dtype=float)


class _GroundStep(_Step):
    static = True

    def __init__(self, name: str, x: tuple[int, Any], y: tuple[int, Any]) -> None:
        self.name, self.x, self.y = name, x, y

    def place(self, st: _State) -> None:
        st.pos[self.name] = (st.val(self.x), st.val(self.y))


class _GroundPolarStep(_Step):
    static = True

    def __init__(self, name: str, origin: str, length: tuple[int, Any],
                 angle: tuple[int, Any]) -> None:
        self.name, self.origin, self.length, self.angle = name, origin, length, angle

    def place(self, st: _State) -> None:
        ox, oy = st.pos[self.origin]
        c, s = cos_sin(st.val(self.angle))
        r = st.val(self.length)
        st.pos[self.name] = (ox + r * c, oy + r * s)


class _CrankStep(_Step):
    def __init__(self, name: str, pivot: str, length: tuple[int, Any],
                 phase: tuple[int, Any]) -> None:
        self.name, self.pivot, self.length, self.phase = name, pivot, length, phase

    def prepare(self, st: _State) -> None:
        phase = st.val(self.phase)
        zero = self.phase[0] == 0 and phase == 0.0
        st.const[self.name] = (None if zero else phase, _ref_f(st, self.length))

    def place(self, st: _State) -> None:
        phase, r = st.const[self.name]
        q = st.q if phase is None else np.add(st.q, phase)
        st.pos[self.name] = dyads._crank_kernel(st.pos[self.pivot], r, q)

    def velocity(self, st: _State, vel: dict[str, Any]) -> None:
        vel[self.name] = dyads.crank_velocity(st.pos[self.name], st.pos[self.pivot])


class _SliderStep(_Step):
    def __init__(self, name: str, through: str, angle: tuple[int, Any]) -> None:
        self.name, self.through, self.angle = name, through, angle

    def prepare(self, st: _State) -> None:
        st.aux[self.name] = cos_sin(st.val(self.angle))

    def place(self, st: _State) -> None:
        st.pos[self.name] = dyads.slider(st.pos[self.through], st.aux[self.name], st.q)

    def velocity(self, st: _State, vel: dict[str, Any]) -> None:
        vel[self.name] = dyads.slider_velocity(st.aux[self.name])


class _RRRStep(_Step):
    def __init__(self, name: str, p1: str, p2: str, l1: tuple[int, Any], l2: tuple[int, Any],
                 sign: tuple[int, Any]) -> None:
        self.name, self.p1, self.p2, self.l1, self.l2, self.sign = name, p1, p2, l1, l2, sign

    def prepare(self, st: _State) -> None:
        if self.static:
            self.place(st)
            return
        st.const[self.name] = (*dyads.rrr_constants(st.val(self.l1), st.val(self.l2)),
                               st.val(self.sign))

    def place(self, st: _State) -> None:
        if self.static:
            x, y, rad = dyads.rrr(st.pos[self.p1], st.pos[self.p2], st.val(self.l1),
                                  st.val(self.l2), st.val(self.sign))
        else:
            (x1, y1), (x2, y2) = st.pos[self.p1], st.pos[self.p2]
            c1, c2, sign = st.const[self.name]
            F = st.shape
            x, y, rad = dyads._rrr_kernel(dyads._full(x2, x1, F), dyads._full(y2, y1, F),
                                          x2, y2, c1, c2, sign)
        st.pos[self.name] = (x, y)
        st.rad[self.name] = rad

    def velocity(self, st: _State, vel: dict[str, Any]) -> None:
        vel[self.name] = _none_if_zero(dyads.rrr_velocity(
            st.pos[self.name], st.pos[self.p1], st.pos[self.p2], vel[self.p1], vel[self.p2]),
            vel[self.p1], vel[self.p2])


def _none_if_zero(v: Any, *parents: Any) -> Any:
    return None if all(p is None for p in parents) else v


class _RRPStep(_Step):
    def __init__(self, name: str, origin: str, length: tuple[int, Any], through: str,
                 angle: tuple[int, Any] | None, along: str | None,
                 sign: tuple[int, Any]) -> None:
        self.name, self.origin, self.length = name, origin, length
        self.through, self.angle, self.along, self.sign = through, angle, along, sign

    def _direction(self, st: _State) -> tuple[Any, Any]:
        if self.along is None:
            return cos_sin(st.val(self.angle))  # type: ignore[arg-type]
        (ox, oy), (ex, ey) = st.pos[self.through], st.pos[self.along]
        dx = np.subtract(ex, ox)
        dy = np.subtract(ey, oy)
        inv = 1.0 / np.sqrt(dx * dx + dy * dy)
        dx *= inv
        dy *= inv
        if self.angle is not None:
            c, s = cos_sin(st.val(self.angle))
            dx, dy = dx * c - dy * s, dx * s + dy * c
        return dx, dy

    def prepare(self, st: _State) -> None:
        if self.static:
            self.place(st)
            return
        fixed = self._direction(st) if self.along is None else None
        l = _ref_f(st, self.length)
        st.const[self.name] = (fixed, l * l, st.val(self.sign))

    def place(self, st: _State) -> None:
        if self.static:
            u = self._direction(st)
            st.aux[self.name] = u
            x, y, rad = dyads.rrp(st.pos[self.origin], st.val(self.length),
                                  st.pos[self.through], u, st.val(self.sign))
        else:
            fixed, ll, sign = st.const[self.name]
            u = fixed if fixed is not None else self._direction(st)
            st.aux[self.name] = u
            (px, py), (ox, oy) = st.pos[self.origin], st.pos[self.through]
            F = st.shape
            x, y, rad = dyads._rrp_kernel(dyads._full(ox, px, F), dyads._full(oy, py, F),
                                          ox, oy, u[0], u[1], ll, sign)
        st.pos[self.name] = (x, y)
        st.rad[self.name] = rad

    def velocity(self, st: _State, vel: dict[str, Any]) -> None:
        vt = vel[self.through]
        omega = None
        parents = [vel[self.origin], vt]
        if self.along is not None:
            va = vel[self.along]
            parents.append(va)
            if not (vt is None and va is None):
                omega = dyads.angular_velocity(st.pos[self.through], st.pos[self.along], vt, va)
        vel[self.name] = _none_if_zero(dyads.rrp_velocity(
            st.pos[self.name], st.pos[self.origin], st.pos[self.through], st.aux[self.name],
            vel[self.origin], vt, omega), *parents)


class _RigidStep(_Step):
    def __init__(self, name: str, frame: tuple[str, str], form: str, a: tuple[int, Any],
                 b: tuple[int, Any], sign: tuple[int, Any],
                 frame_length: tuple[int, Any] | str | None) -> None:
        self.name, self.frame, self.form, self.a, self.b = name, frame, form, a, b
        self.sign, self.frame_length = sign, frame_length
        # a polar point at a literal angle: its cosine and sine, once
        self._cs = cos_sin(b[1]) if form == "polar" and b[0] == 0 else None

    def _frame(self, st: _State) -> Any:
        fl = self.frame_length
        if fl is None:
            return None
        if fl == "ground":  # both frame joints are ground pivots: per design
            (x1, y1), (x2, y2) = st.pos[self.frame[0]], st.pos[self.frame[1]]
            dx = np.subtract(x2, x1)
            dy = np.subtract(y2, y1)
            return np.sqrt(dx * dx + dy * dy)
        return st.val(fl)  # type: ignore[arg-type]

    def prepare(self, st: _State) -> None:
        if self.static:
            self.place(st)
            return
        L = self._frame(st)
        st.aux[self.name] = L
        a, b = st.val(self.a), st.val(self.b)
        if self._cs is not None:  # dyads.polar_factors at a literal angle
            r = _ref_f(st, self.a)
            a, b = r * self._cs[0], r * self._cs[1]
        elif self.form == "polar":
            a, b = dyads.polar_factors(a, b)
        if L is None:  # the factors need the frame's length at each position
            st.const[self.name] = (a, b)
        elif self.form == "triangle":
            fx, fy, rad = dyads._triangle_factors_kernel(L, a, b, st.val(self.sign))
            st.const[self.name] = (fx, fy)
            st.rad[self.name] = rad
        else:  # coords, polar: (u + j·v)/L, as dyads.coords
            inv = 1.0 / (L if isinstance(L, float) else np.asarray(L, dtype=float))
            st.const[self.name] = (np.multiply(a, inv), np.multiply(b, inv))

    def place(self, st: _State) -> None:
        j1, j2 = st.pos[self.frame[0]], st.pos[self.frame[1]]
        if self.static:
            L = self._frame(st)
            st.aux[self.name] = L
            a, b = st.val(self.a), st.val(self.b)
            if self.form == "coords":
                st.pos[self.name] = dyads.coords(j1, j2, a, b, L)
            elif self.form == "polar":
                st.pos[self.name] = dyads.polar(j1, j2, a, b, L)
            else:
                x, y, rad = dyads.triangle(j1, j2, a, b, st.val(self.sign), L)
                st.pos[self.name] = (x, y)
                st.rad[self.name] = rad
            return
        (x1, y1), (x2, y2) = j1, j2
        F = st.shape
        dx = dyads._full(x2, x1, F)
        dy = dyads._full(y2, y1, F)
        if st.aux[self.name] is not None:
            fx, fy = st.const[self.name]
        elif self.form == "triangle":  # the frame's length from the placed joints
            dd = dx * dx
            dd += dy * dy
            a, b = st.const[self.name]
            fx, fy, rad = dyads._triangle_factors_kernel(np.sqrt(dd), a, b, st.val(self.sign))
            st.rad[self.name] = rad
        else:
            u, v = st.const[self.name]
            inv = dx * dx
            inv += dy * dy
            np.sqrt(inv, out=inv)
            np.divide(1.0, inv, out=inv)
            fx = np.multiply(u, inv)
            fy = np.multiply(v, inv)
        st.pos[self.name] = dyads._frame_point_kernel(x1, y1, dx, dy, fx, fy)

    def velocity(self, st: _State, vel: dict[str, Any]) -> None:
        v1, v2 = vel[self.frame[0]], vel[self.frame[1]]
        if v1 is None and v2 is None:
            vel[self.name] = None
            return
        L = st.aux[self.name]
        vel[self.name] = dyads.rigid_velocity(
            st.pos[self.name], st.pos[self.frame[0]], st.pos[self.frame[1]], v1, v2,
            None if L is None else L * L)


# -------------------------------------------------------------------- results
class _Views(Mapping[str, FloatArray]):
    """Read-only mapping of internal (p, n) arrays as (n, p) views."""

    def __init__(self, data: Mapping[str, Any], shape: tuple[int, int],
                 names: tuple[str, ...] | None = None) -> None:
        self._data = data
        self._shape = shape
        self._names = tuple(data) if names is None else names

    def __getitem__(self, key: str) -> FloatArray:
        if key not in self._names:
            raise KeyError(f"{key!r} (known: {', '.join(self._names)})")
        return _out(self._data[key], self._shape)

    def __iter__(self) -> Iterator[str]:
        return iter(self._names)

    def __len__(self) -> int:
        return len(self._names)


class _PosViews(_Views):
    """:class:`_Views` of one coordinate (0: x, 1: y) of the joints' positions."""

    def __init__(self, pos: Mapping[str, tuple[Any, Any]], axis: int, shape: tuple[int, int],
                 names: tuple[str, ...]) -> None:
        self._pos = pos
        self._axis = axis
        self._shape = shape
        self._names = names

    def __getitem__(self, key: str) -> FloatArray:
        p = self._pos.get(key)
        if p is None:
            raise KeyError(f"{key!r} (known: {', '.join(self._names)})")
        return _out(p[self._axis], self._shape)


def _out(a: Any, shape: tuple[int, int]) -> FloatArray:
    """An internal (p, n)-broadcastable array as a read-only (n, p) view."""
    if type(a) is np.ndarray and a.shape == shape and a.dtype == np.float64:
        v = a.T  # the common case: a full (p, n) array; the same view, cheaper
        v.flags.writeable = False
        return v
    return np.broadcast_to(np.asarray(a, dtype=float), shape).T


class Motion:
    """One evaluation of a :class:`Program`: every output is an array (n, p).

    Attributes
    ----------
    x, y : Mapping[str, ndarray]
        Every joint's coordinates (views; ground joints broadcast).
    radicand : Mapping[str, ndarray]
        Each placement's assembly margin (RRR, RRP and triangle joints): ``>= 0``
        assembles, negative where it does not (the joint is then NaN).
    """

    def __init__(self, program: Program, st: _State) -> None:
        self.program = program
        self._st = st
        self._shape = (st.p, st.n)
        self.x = _PosViews(st.pos, 0, self._shape, program.joints)
        self.y = _PosViews(st.pos, 1, self._shape, program.joints)
        self.radicand = _Views(st.rad, self._shape,
                               tuple(j for j in program.joints if j in st.rad))

    @property
    def shape(self) -> tuple[int, int]:
        """``(n, p)``: designs, positions."""
        return (self._st.n, self._st.p)

    def point(self, name: str) -> NDArray[np.complex128]:
        """Joint ``name`` as complex numbers ``x + j·y``."""
        return self.x[name] + 1j * self.y[name]

    def placed(self) -> tuple[FloatArray, FloatArray, tuple[str, ...]] | None:
        """The compiled placement loop's own arrays, where it placed this motion: every
        joint's position ``xy`` (J, 2, p, n) in :attr:`Program.joints` order, the
        radicands ``rad`` (R, p, n) and their joints' names; None where numpy placed
        it.  For a compiled kernel that reads the motion whole
        (:mod:`~mechsynth.kinematics.jit_extrema`)."""
        got = self._st.placed
        return None if got is None else (got[0], got[1], got[2].rad_names)

    @property
    def assembled(self) -> NDArray[np.bool_]:
        """True where every radicand is ``>= 0`` (NaN counts as not assembled)."""
        ok = np.ones(self._shape, dtype=bool)
        with np.errstate(invalid="ignore"):
            for r in self._st.rad.values():
                ok &= np.asarray(r) >= 0.0
        return ok.T

    # ---- angles
    def transmission_angle(self, name: str) -> FloatArray:
        """Angle in [0, π] at RRR joint ``name`` between its two links (C → p1, C → p2)."""
        step = self.program._steps_by_name.get(name)
        if not isinstance(step, _RRRStep):
            raise KeyError(f"{name!r} is not an RRR joint (RRR joints: "
                           f"{', '.join(self.program.rrr_joints) or 'none'})")
        pos = self._st.pos
        (cx, cy), (ax, ay), (bx, by) = pos[name], pos[step.p1], pos[step.p2]
        with np.errstate(**_QUIET):
            ux = np.subtract(ax, cx)
            uy = np.subtract(ay, cy)
            vx = np.subtract(bx, cx)
            vy = np.subtract(by, cy)
            mu = np.arctan2(np.abs(ux * vy - uy * vx), ux * vx + uy * vy)
        return _out(mu, self._shape)

    @property
    def transmission(self) -> dict[str, FloatArray]:
        """Transmission angle of every RRR joint."""
        return {k: self.transmission_angle(k) for k in self.program.rrr_joints}

    def link_angle(self, name: str) -> FloatArray:
        """Direction of link ``name``: angle of its first → second (rigid) joint."""
        j1, j2 = self.program._link_frame(name)
        (x1, y1), (x2, y2) = self._st.pos[j1], self._st.pos[j2]
        with np.errstate(**_QUIET):
            t = np.arctan2(np.subtract(y2, y1), np.subtract(x2, x1))
        return _out(t, self._shape)

    # ---- velocities (d/dq), computed on first use
    def _velocities(self) -> dict[str, Any]:
        st = self._st
        if st.vel is None:
            vel: dict[str, Any] = {}
            for step in self.program._steps:
                step.velocity(st, vel)
            st.vel = vel
        return st.vel

    def velocity(self, name: str) -> NDArray[np.complex128]:
        """d(joint)/dq as complex numbers (zero for ground joints)."""
        v = self._velocities()[self._known(name)]
        if v is None:
            return np.zeros(self.shape, dtype=complex)
        return _out(v[0], self._shape) + 1j * _out(v[1], self._shape)

    @property
    def vx(self) -> Mapping[str, FloatArray]:
        """x components of the joint velocities d/dq."""
        vel = self._velocities()
        return _Views({k: 0.0 if v is None else v[0] for k, v in vel.items()}, self._shape)

    @property
    def vy(self) -> Mapping[str, FloatArray]:
        """y components of the joint velocities d/dq."""
        vel = self._velocities()
        return _Views({k: 0.0 if v is None else v[1] for k, v in vel.items()}, self._shape)

    def _known(self, name: str) -> str:
        if name not in self._st.pos:
            raise KeyError(f"{name!r} is not a joint (joints: {', '.join(self.program.joints)})")
        return name

    def _omega(self, link: str) -> Any:
        j1, j2 = self.program._link_frame(link)
        vel = self._velocities()
        return dyads.angular_velocity(self._st.pos[j1], self._st.pos[j2], vel[j1], vel[j2])

    def angular_velocity(self, link: str) -> FloatArray:
        """dθ/dq of link ``link`` (zero for the ground)."""
        return _out(self._omega(link), self._shape)

    def instant_centre(self, link: str, relative_to: str = "ground") -> NDArray[np.complex128]:
        """Instant centre of ``link`` relative to ``relative_to``: ``X = P1 + j·w/Ω``.

        ``P1`` is the link's first joint, ``w`` the velocity of ``P1`` relative to
        the other link (that link's velocity field evaluated at ``P1``) and ``Ω``
        the relative angular velocity.  Where ``Ω = 0`` (pure relative
        translation) the centre is at infinity: a non-finite value, no warning.
        """
        a1, _ = self.program._link_frame(link)
        b1, _ = self.program._link_frame(relative_to)
        vel = self._velocities()
        pos = self._st.pos
        wa = self._omega(link)
        wb = self._omega(relative_to)
        va, vb = vel[a1], vel[b1]
        (px, py), (bx, by) = pos[a1], pos[b1]
        with np.errstate(**_QUIET):
            wx = (0.0 if va is None else va[0]) - (0.0 if vb is None else vb[0])
            wy = (0.0 if va is None else va[1]) - (0.0 if vb is None else vb[1])
            # velocity field of the other link at P1: vb + ωb·j·(P1 − B1)
            wx = wx + wb * np.subtract(py, by)
            wy = wy - wb * np.subtract(px, bx)
            om = np.subtract(wa, wb)
            X = px - wy / om
            Y = py + wx / om
        out = np.empty((self._st.n, self._st.p), dtype=complex)
        out.real = _out(X, self._shape)  # not X + 1j·Y: inf·1j would be NaN, with a warning
        out.imag = _out(Y, self._shape)
        return out


# -------------------------------------------------------------------- program
class Program:
    """A compiled linkage: ``program(X, inputs) -> Motion``.

    Attributes
    ----------
    linkage : Linkage
    variables : tuple of ProgramVariable
        Every declared variable (fixed and shared ones included).
    columns : tuple of str
        The design columns of ``X``, in order (variables neither fixed nor
        shared, in declaration order).
    lower, upper : ndarray (d,)
        Default bounds of the columns.
    periodic : ndarray of bool (d,)
        Columns of kind "angle" whose bounds span exactly one turn.
    joints : tuple of str
        Every joint, in placement order.
    links : dict[str, tuple[str, ...]]
    tracked, ground : tuple of str
        Tracked points; ground joints.
    input : str
        The input joint; ``input_kind`` is ``"crank"`` or ``"slider"``.
    input_range : (float, float) or None
        The declared working range of the input (a crank: one turn by default).
    mobility : int
        Gruebler's count (1).
    """

    def __init__(self, linkage: Linkage, steps: list[_Step], variables: tuple[ProgramVariable, ...],
                 columns: tuple[str, ...], sign_columns: tuple[int, ...], mobility: int,
                 frames: dict[str, tuple[str, str]]) -> None:
        self.linkage = linkage
        self._steps = steps
        self._moving = tuple(s for s in steps if not s.static)
        self._steps_by_name = {s.name: s for s in steps}
        self.variables = variables
        self.columns = columns
        self._sign_columns = sign_columns
        self.mobility = mobility
        self._frames = frames
        by = {v.name: v for v in variables}
        self.lower = np.array([by[c].lower for c in columns], dtype=float)
        self.upper = np.array([by[c].upper for c in columns], dtype=float)
        self.periodic = np.array(
            [by[c].kind == "angle" and np.isclose(by[c].upper - by[c].lower, 2 * np.pi,
                                                  rtol=0.0, atol=1e-12) for c in columns],
            dtype=bool)
        self.joints = tuple(s.name for s in steps)
        self.links = {lk.name: lk.joints for lk in linkage.links}
        self.tracked = linkage.tracked
        self.ground = linkage.ground_joints
        inp = linkage.input
        self.input = inp.name
        self.input_kind = inp.element
        self.input_range = linkage.input_range
        if self.input_range is None and self.input_kind == "crank":
            self.input_range = (0.0, 2 * np.pi)
        self.rrr_joints = tuple(s.name for s in steps if isinstance(s, _RRRStep))

    @property
    def dim(self) -> int:
        """Number of design columns ``d``."""
        return len(self.columns)

    def variable(self, name: str) -> ProgramVariable:
        """The variable ``name``."""
        for v in self.variables:
            if v.name == name:
                return v
        raise KeyError(name)

    def default_design(self) -> FloatArray:
        """The working design (d,) from the variables' defaults."""
        out = []
        for c in self.columns:
            v = self.variable(c)
            if v.default is None:
                raise LinkageError(f"variable {c!r}: has no default (give default = v)")
            out.append(v.default)
        return np.array(out, dtype=float)

    def design(self, values: Mapping[str, float] | None = None, **kw: float) -> FloatArray:
        """A design row (d,) from named values, the others at their defaults."""
        vals = {**(values or {}), **kw}
        bad = [k for k in vals if k not in self.columns]
        if bad:
            raise LinkageError(f"variable {bad[0]!r}: is not a design column (columns: "
                               f"{', '.join(self.columns)})")
        out = []
        for c in self.columns:
            if c in vals:
                out.append(float(vals[c]))
            else:
                d = self.variable(c).default
                if d is None:
                    raise LinkageError(f"variable {c!r}: no value given and no default")
                out.append(d)
        return np.array(out, dtype=float)

    def input_samples(self, m: int = 360) -> FloatArray:
        """``m`` inputs evenly over :attr:`input_range` (a full turn: end excluded)."""
        if self.input_range is None:
            raise LinkageError(f"linkage {self.linkage.name!r}: declares no input_range")
        lo, hi = self.input_range
        full = self.input_kind == "crank" and np.isclose(hi - lo, 2 * np.pi)
        return np.linspace(lo, hi, m, endpoint=not full)

    def _link_frame(self, name: str) -> tuple[str, str]:
        try:
            return self._frames[name]
        except KeyError:
            raise KeyError(f"{name!r} is not a link (links: {', '.join(self.links)})") from None

    def __call__(self, X: ArrayLike, inputs: ArrayLike) -> Motion:
        """Evaluate designs ``X`` (n, d) at ``inputs`` (n, p) or (p,) -> :class:`Motion`."""
        return self.bind(X)(inputs)

    def bind(self, X: ArrayLike) -> BoundProgram:
        """The designs ``X`` (n, d) bound: ``bound = program.bind(X); bound(inputs)``.

        Everything that depends on the designs only (ground joints, the constants
        of each placement: dyad lengths squared, a ternary link's frame factor and
        radicand, a fixed line's direction) is computed here once; each call of the
        :class:`BoundProgram` places only what moves with the input.  The results
        are those of ``program(X, inputs)``, bit for bit; a search that evaluates
        the same designs at many inputs (:mod:`~mechsynth.kinematics.solve`)
        binds them once.
        """
        return BoundProgram(self, X)


class BoundProgram:
    """A :class:`Program` with its designs bound (:meth:`Program.bind`).

    Attributes
    ----------
    program : Program
    n : int
        Number of designs.
    """

    def __init__(self, program: Program, X: ArrayLike) -> None:
        X = np.asarray(X, dtype=float)
        if X.ndim == 1:
            X = X[None, :]
        if X.ndim != 2 or X.shape[1] != program.dim:
            raise ValueError(f"X must have shape (n, {program.dim}) (columns: "
                             f"{', '.join(program.columns)}), got {X.shape}")
        self.program = program
        self.n = n = X.shape[0]
        XT = np.ascontiguousarray(X.T)
        vals: list[Any] = list(XT)
        for c in program._sign_columns:
            vals.append(np.where(XT[c] >= 0.0, 1.0, -1.0))
        st = _State(vals, n)
        with np.errstate(**_QUIET):
            for step in program._steps:
                step.prepare(st)
        self._st = st
        self._compiled: tuple[Any, ...] | None = None

    def design_radicand(self, name: str) -> FloatArray | None:
        """The radicand (n,) of placement ``name`` where it depends on the designs only
        (a ternary triangle on a link of known length, any static placement), known
        without an evaluation; None for one that moves with the input."""
        r = self._st.rad.get(name)
        if r is None:
            return None
        if type(r) is np.ndarray and r.shape == (self.n,):
            return r
        return np.broadcast_to(np.asarray(r, dtype=float), (self.n,))

    def instructions(self) -> tuple[Any, ...]:
        """What the compiled loop reads for these designs (built once, kept): the
        program's instruction table (a ``_Table``: ``ops``, ``static_rows``,
        ``rad_names``, …), the static joints' positions (J, 2, n), the per-design
        constants (m, n) and the crank's phase (n,) or None
        (:func:`~mechsynth.kinematics.jit.place`).  For a kernel that places
        joints itself (e.g. :mod:`~mechsynth.problems.biped_kernel`)."""
        if self._compiled is None:
            self._compiled = _compiled_constants(self.program, self._st, self.n)
        return self._compiled

    def __call__(self, inputs: ArrayLike) -> Motion:
        """Evaluate the bound designs at ``inputs`` (n, p) or (p,) -> :class:`Motion`."""
        n = self.n
        q = np.asarray(inputs, dtype=float)
        if q.ndim == 1:
            qT = q[:, None]
            p = q.shape[0]
        elif q.ndim == 2 and q.shape[0] in (1, n):
            qT = np.ascontiguousarray(q.T)
            p = q.shape[1]
        else:
            raise ValueError(f"inputs must have shape (n, p) with n = {n}, or (p,), "
                             f"got {q.shape}")
        prog = self.program
        st = self._st.fork(qT, p)
        if prog._moving and _use_compiled(n * p * len(prog._moving)):
            _place_compiled(prog, st, self.instructions())
            return Motion(prog, st)
        with np.errstate(**_QUIET):
            for step in prog._moving:
                step.place(st)
        return Motion(prog, st)


# ------------------------------------------------------------- compiled backend
def _use_compiled(work: int) -> bool:
    from .jit import use_compiled

    return use_compiled(work)


@dataclass(frozen=True)
class _Table:
    """A program's moving placements as an instruction table (:mod:`~mechsynth.kinematics.jit`)."""

    ops: NDArray[np.int64]
    static_rows: NDArray[np.int64]
    n_const: int
    n_rad: int
    n_aux: int
    rad_names: tuple[str, ...]
    aux_names: tuple[str, ...]


def _table(program: Program) -> _Table:
    """The instruction table of ``program`` (built once, kept on the program)."""
    tab = program.__dict__.get("_jit_table")
    if tab is not None:
        return tab
    from . import jit

    idx = {name: i for i, name in enumerate(program.joints)}
    rows: list[list[int]] = []
    n_const = 0
    rad_names: list[str] = []
    aux_names: list[str] = []
    for step in program._moving:
        row = [0] * jit.WIDTH
        row[jit.OUT] = idx[step.name]
        row[jit.K] = n_const
        if isinstance(step, _CrankStep):
            row[jit.OP], row[jit.A] = jit.CRANK, idx[step.pivot]
            n_const += 1
        elif isinstance(step, _SliderStep):
            row[jit.OP], row[jit.A] = jit.SLIDER, idx[step.through]
            n_const += 2
        elif isinstance(step, _RRRStep):
            row[jit.OP], row[jit.A], row[jit.B] = jit.RRR, idx[step.p1], idx[step.p2]
            n_const += 3
        elif isinstance(step, _RRPStep):
            row[jit.A], row[jit.B] = idx[step.origin], idx[step.through]
            if step.along is None:
                row[jit.OP] = jit.RRP_FIXED
                n_const += 4
            else:
                row[jit.OP], row[jit.C] = jit.RRP_ALONG, idx[step.along]
                row[jit.FLAG] = int(step.angle is not None)
                row[jit.AUX] = len(aux_names)
                aux_names.append(step.name)
                n_const += 6
        else:
            assert isinstance(step, _RigidStep)
            row[jit.A], row[jit.B] = idx[step.frame[0]], idx[step.frame[1]]
            if step.frame_length is not None:
                row[jit.OP] = jit.RIGID_KNOWN
                n_const += 2
            elif step.form == "triangle":
                row[jit.OP] = jit.RIGID_TRIANGLE
                n_const += 3
            else:
                row[jit.OP] = jit.RIGID_FRAME
                n_const += 2
        if row[jit.OP] in (jit.RRR, jit.RRP_FIXED, jit.RRP_ALONG, jit.RIGID_TRIANGLE):
            row[jit.RAD] = len(rad_names)
            rad_names.append(step.name)
        rows.append(row)
    static_rows = np.array([idx[s.name] for s in program._steps if s.static], dtype=np.int64)
    tab = _Table(np.array(rows, dtype=np.int64).reshape(-1, jit.WIDTH), static_rows,
                 n_const, len(rad_names),
                 len(aux_names), tuple(rad_names), tuple(aux_names))
    program.__dict__["_jit_table"] = tab
    return tab


def _compiled_constants(program: Program, st: _State, n: int) -> tuple[Any, ...]:
    """Per-design inputs of the compiled loop from a prepared state: the static joints'
    positions (J, 2, n) and the constants (m, n) of every moving placement, read from
    what :meth:`_Step.prepare` computed (one source for both backends)."""
    tab = _table(program)
    sxy = np.zeros((len(program.joints), 2, n))
    for j in tab.static_rows:
        x, y = st.pos[program.joints[j]]
        sxy[j, 0] = x
        sxy[j, 1] = y
    const = np.empty((tab.n_const, n))
    rows: list[Any] = []
    crank: Any = None
    for step in program._moving:
        if isinstance(step, _CrankStep):
            phase, r = st.const[step.name]
            if phase is not None:
                crank = np.empty(n)
                crank[:] = phase
            rows.append(r)
        elif isinstance(step, _SliderStep):
            rows.extend(st.aux[step.name])
        elif isinstance(step, _RRRStep):
            rows.extend(st.const[step.name])
        elif isinstance(step, _RRPStep):
            fixed, ll, sign = st.const[step.name]
            if step.along is None:
                rows.extend((fixed[0], fixed[1], ll, sign))
            else:
                ca, sa = cos_sin(st.val(step.angle)) if step.angle is not None else (1.0, 0.0)
                rows.extend((0.0, 0.0, ll, sign, ca, sa))
        elif step.frame_length is not None or step.form != "triangle":
            rows.extend(st.const[step.name])
        else:
            a, b = st.const[step.name]
            rows.extend((a, b, st.val(step.sign)))
    for i, v in enumerate(rows):
        const[i] = v
    return tab, sxy, const, crank


def _place_compiled(prog: Program, st: _State, compiled: tuple[Any, ...]) -> None:
    """Place the moving joints of ``st`` with the compiled loop (bit-equal to the
    numpy steps)."""
    from . import jit

    tab, sxy, const, phase = compiled
    q = np.ascontiguousarray(st.q, dtype=float)
    xy, rad, aux = jit.place(tab.ops, tab.static_rows, sxy, const, q, phase, st.p,
                             tab.n_rad, tab.n_aux)
    st.placed = (xy, rad, tab)
    pos = st.pos
    for m, step in zip(tab.ops[:, jit.OUT], prog._moving, strict=True):
        pos[step.name] = (xy[m, 0], xy[m, 1])
    for r, name in enumerate(tab.rad_names):
        st.rad[name] = rad[r]
    for a, name in enumerate(tab.aux_names):
        st.aux[name] = (aux[a, 0], aux[a, 1])
    for step in prog._moving:
        if isinstance(step, _RRPStep) and step.along is None:
            st.aux[step.name] = st.const[step.name][0]


# ------------------------------------------------------------------- compiler
def compile_linkage(linkage: Linkage) -> Program:
    """Order, check and compile ``linkage`` into a :class:`Program`.

    Raises
    ------
    LinkageError
        A joint that cannot be placed by dyads (a cycle), a link that is not
        rigid under its joints' placements or misses a joint a placement needs,
        or a mobility other than 1.
    """
    if not isinstance(linkage, Linkage):
        raise LinkageError(f"compile_linkage: expected a Linkage, found {type(linkage).__name__}")
    joints = {j.name: j for j in linkage.joints}
    links = {lk.name: lk.joints for lk in linkage.links}
    order = _order(linkage.joints)
    guides = _guides(joints, links)
    _check_links(joints, links, guides)
    mobility, j1, js, nl = _gruebler(joints, links, guides)
    if mobility != 1:
        raise LinkageError(
            f"linkage {linkage.name!r}: wrong mobility: Gruebler's count M = 3(n − 1) − 2·j1 − "
            f"j_slot = 3·({nl} − 1) − 2·{j1} − {js} = {mobility} (links n = {nl}, pin joints "
            f"j1 = {j1}, pin-in-slot contacts j_slot = {js}); a linkage driven by one input "
            "needs M = 1")
    # variables -> columns
    columns: list[str] = []
    col_of: dict[str, int] = {}
    for v in linkage.variables:
        if v.value is None and v.same_as is None:
            col_of[v.name] = len(columns)
            columns.append(v.name)
    vdict = {v.name: v for v in linkage.variables}
    sign_cols: list[int] = []
    sign_slot: dict[int, int] = {}

    def ref(r: Ref) -> tuple[int, Any]:
        if not isinstance(r, str):
            return (0, float(r))
        v = vdict[r]
        base = vdict[v.same_as] if v.same_as is not None else v
        if base.value is not None:
            return (0, float(base.value))
        c = col_of[base.name]
        if base.kind == "sign":
            if c not in sign_slot:
                sign_slot[c] = len(columns) + len(sign_cols)
                sign_cols.append(c)
            return (1, sign_slot[c])
        return (1, c)

    bars = _bar_lengths(joints)
    steps: list[_Step] = []
    for name in order:
        j = joints[name]
        p = j.placement
        if isinstance(p, Ground):
            steps.append(_GroundStep(name, ref(p.x), ref(p.y)))
        elif isinstance(p, GroundPolar):
            steps.append(_GroundPolarStep(name, p.origin, ref(p.length), ref(p.angle)))
        elif isinstance(p, Crank):
            steps.append(_CrankStep(name, p.pivot, ref(p.length), ref(p.phase)))
        elif isinstance(p, Slider):
            steps.append(_SliderStep(name, p.through, ref(p.angle)))
        elif isinstance(p, RRR):
            steps.append(_RRRStep(name, p.p1, p.p2, ref(p.l1), ref(p.l2), ref(p.sign)))
        elif isinstance(p, RRP):
            steps.append(_RRPStep(name, p.origin, ref(p.length), p.line.through,
                                  None if p.line.angle is None else ref(p.line.angle),
                                  p.line.along, ref(p.sign)))
        else:
            assert isinstance(p, Rigid)
            f1, f2 = p.frame
            known = bars.get(frozenset((f1, f2)))
            fl: tuple[int, Any] | str | None
            if known == "ground":
                fl = "ground"
            elif known is not None and known != "rigid":
                fl = ref(known)
            else:
                fl = None
            steps.append(_RigidStep(name, p.frame, p.form, ref(p.a), ref(p.b), ref(p.sign), fl))
    # static steps: placed from ground joints only (once per bound design set)
    static: set[str] = set()
    for step in steps:
        j = joints[step.name]
        if isinstance(j.placement, (Crank, Slider)):
            step.static = False
        elif isinstance(j.placement, (Ground, GroundPolar)):
            step.static = True
        else:
            step.static = all(d in static for d in j.depends_on)
        if step.static:
            static.add(step.name)
    pvars = []
    for v in linkage.variables:
        base = vdict[v.same_as] if v.same_as is not None else v
        lo, hi = base.bounds if (base.bounds is not None and base.value is None) else (None, None)
        pvars.append(ProgramVariable(v.name, v.kind, lo, hi, base.value, base.default,
                                     v.period, col_of.get(base.name), v.same_as))
    frames = {lname: _frame_of(lname, members, guides) for lname, members in links.items()}
    return Program(linkage, steps, tuple(pvars), tuple(columns), tuple(sign_cols), mobility,
                   frames)


def _order(joints: tuple[Joint, ...]) -> list[str]:
    """Topological order of the placements (declaration order among the ready ones)."""
    placed: list[str] = []
    done: set[str] = set()
    pending = list(joints)
    while pending:
        ready = [j for j in pending if all(d in done for d in j.depends_on)]
        if not ready:
            waits = {j.name: [d for d in j.depends_on if d not in done] for j in pending}
            cyc = _cycle(waits)
            first = pending[0]
            detail = "; ".join(f"{k} waits for {', '.join(v)}" for k, v in waits.items())
            raise LinkageError(
                f"joint {first.name!r} ({first.element}): cannot be placed by dyads: it waits "
                f"for {', '.join(repr(d) for d in waits[first.name])}, which are never placed "
                f"({detail})" + (f"; cycle: {' → '.join(cyc)}" if cyc else ""))
        for j in ready:
            placed.append(j.name)
            done.add(j.name)
        pending = [j for j in pending if j.name not in done]
    return placed


def _cycle(waits: dict[str, list[str]]) -> list[str]:
    """One cycle of the waiting graph, as a path that ends where it starts."""
    start = next(iter(waits))
    path = [start]
    seen = {start: 0}
    cur = start
    while True:
        nxt = next((d for d in waits.get(cur, []) if d in waits), None)
        if nxt is None:
            return []
        if nxt in seen:
            return [*path[seen[nxt]:], nxt]
        seen[nxt] = len(path)
        path.append(nxt)
        cur = nxt


def _guides(joints: dict[str, Joint], links: dict[str, tuple[str, ...]]) -> dict[str, str]:
    """The guide link of each sliding joint (RRP joint or linear input)."""
    out: dict[str, str] = {}
    for name, j in joints.items():
        p = j.placement
        if isinstance(p, Slider) or (isinstance(p, RRP) and p.line.along is None):
            out[name] = "ground"
        elif isinstance(p, RRP):
            pair = {p.line.through, p.line.along}
            cands = [ln for ln, m in links.items() if pair <= set(m) and name in m]
            if not cands:
                cands = [ln for ln, m in links.items() if pair <= set(m)]
            if not cands:
                raise LinkageError(
                    f"joint {name!r} (rrp): its line runs through {p.line.through!r} and "
                    f"{p.line.along!r}, but no link lists both (the line's guide link)")
            out[name] = cands[0]
        if name in out and name not in links[out[name]]:
            raise LinkageError(
                f"joint {name!r} ({j.element}): slides on a line of link {out[name]!r}, which "
                f"must list it (a pin-in-slot contact); link {out[name]!r} lists "
                f"{', '.join(links[out[name]])}")
    return out


def _bar_lengths(joints: dict[str, Joint]) -> dict[frozenset[str], Any]:
    """Pairs of joints at a fixed distance, with that distance (a Ref) or 'ground'/'rigid'."""
    bars: dict[frozenset[str], Any] = {}
    ground = [n for n, j in joints.items() if j.element == "ground"]
    for a in ground:
        for b in ground:
            if a != b:
                bars[frozenset((a, b))] = "ground"
    for name, j in joints.items():
        p = j.placement
        if isinstance(p, GroundPolar):
            bars[frozenset((name, p.origin))] = p.length
        elif isinstance(p, Crank):
            bars[frozenset((name, p.pivot))] = p.length
        elif isinstance(p, RRR):
            bars[frozenset((name, p.p1))] = p.l1
            bars[frozenset((name, p.p2))] = p.l2
        elif isinstance(p, RRP):
            bars[frozenset((name, p.origin))] = p.length
        elif isinstance(p, Rigid):
            f1, f2 = p.frame
            if p.form == "polar":
                bars[frozenset((name, f1))] = p.a
            elif p.form == "triangle":
                bars[frozenset((name, f1))] = p.a
                bars[frozenset((name, f2))] = p.b
            else:
                bars.setdefault(frozenset((name, f1)), "rigid")
            bars.setdefault(frozenset((name, f2)), "rigid")
    return bars


def _check_links(joints: dict[str, Joint], links: dict[str, tuple[str, ...]],
                 guides: dict[str, str]) -> None:
    """Every placement's lengths lie in links; every link is rigid under the placements."""

    def shared(*names: str) -> bool:
        return any(set(names) <= set(m) for m in links.values())

    for name, j in joints.items():
        p = j.placement
        w = f"joint {name!r} ({j.element})"
        if isinstance(p, Crank) and not shared(name, p.pivot):
            raise LinkageError(f"{w}: no link lists both {p.pivot!r} and {name!r} (the crank)")
        if isinstance(p, RRR):
            for par in (p.p1, p.p2):
                if not shared(name, par):
                    raise LinkageError(f"{w}: no link lists both {par!r} and {name!r}; each of "
                                       "an RRR joint's two lengths is a link")
            if shared(name, p.p1, p.p2):
                raise LinkageError(f"{w}: {p.p1!r}, {p.p2!r} and {name!r} are on one link, "
                                   "a rigid triangle; place it as a rigid triangle point")
        if isinstance(p, RRP) and not shared(name, p.origin):
            raise LinkageError(f"{w}: no link lists both {p.origin!r} and {name!r} (the length "
                               "of the RRP dyad)")
        if isinstance(p, Rigid) and not shared(name, *p.frame):
            raise LinkageError(f"{w}: no link lists {p.frame[0]!r}, {p.frame[1]!r} and "
                               f"{name!r} together (a rigid point lies in its frame's link)")
    bars = _bar_lengths(joints)
    for lname, members in links.items():
        rigid = [m for m in members if guides.get(m) != lname]
        if len(rigid) < 2:
            raise LinkageError(f"link {lname!r}: needs two joints fixed in it; found "
                               f"{', '.join(rigid) or 'none'} (the others slide on it)")
        grown = _rigid_core(rigid, bars)
        rest = [m for m in rigid if m not in grown]
        if rest:
            m = rest[0]
            how = _how(joints[m])
            raise LinkageError(
                f"link {lname!r}: is not rigid under its joints' placements: "
                f"{', '.join(sorted(grown)) or 'no two joints'} are held by placed lengths, but "
                f"{m!r} ({how}) is not tied to two of them; a link's joints are placed by "
                "lengths or frames within the link")


def _how(j: Joint) -> str:
    deps = j.depends_on
    return f"{j.element} from {', '.join(deps)}" if deps else j.element


def _rigid_core(members: list[str], bars: Mapping[frozenset[str], Any]) -> set[str]:
    """Grow a rigid set from a bar: add joints tied by bars to two of its members."""
    best: set[str] = set()
    for i, a in enumerate(members):
        for b in members[i + 1:]:
            if frozenset((a, b)) not in bars:
                continue
            core = {a, b}
            grew = True
            while grew:
                grew = False
                for m in members:
                    if m in core:
                        continue
                    if sum(frozenset((m, c)) in bars for c in core) >= 2:
                        core.add(m)
                        grew = True
            if len(core) == len(members):
                return core
            if len(core) > len(best):
                best = core
    return best


def _gruebler(joints: dict[str, Joint], links: dict[str, tuple[str, ...]],
              guides: dict[str, str]) -> tuple[int, int, int, int]:
    count = {name: 0 for name in joints}
    for members in links.values():
        for m in members:
            count[m] += 1
    j1 = js = 0
    for name, k in count.items():
        if k < 1:
            continue
        if name in guides:
            js += 1
            j1 += k - 2
        else:
            j1 += k - 1
    nl = len(links)
    return 3 * (nl - 1) - 2 * j1 - js, j1, js, nl


def _frame_of(lname: str, members: tuple[str, ...], guides: dict[str, str]) -> tuple[str, str]:
    rigid = [m for m in members if guides.get(m) != lname]
    return rigid[0], rigid[1]
