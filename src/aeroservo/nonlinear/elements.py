"""Piecewise-linear feedback elements around a linear plant (reference paper Eqs. 8, 10, 11).

An element reads one plant output :math:`y` (e.g. ``"delta_a_right"``, the aileron rotation),
subtracts an optional command signal :math:`\\delta_c` (Eq. 8, the actuator output) to form
its controlling signal

.. math::

    s(t) = y(t) - \\delta_c(t),

and feeds back a force to one plant input :math:`u` (e.g. ``"M_right"``, the hinge moment)
through a continuous piecewise-linear law :math:`u = f(s)`. The breakpoints
:math:`b_1 < \\dots < b_{R-1}` split the :math:`s` axis into :math:`R` regions
:math:`(-\\infty, b_1], [b_1, b_2], \\dots, [b_{R-1}, \\infty)`; in region :math:`r`

.. math::

    u = K_r\\, s + u_{0,r},

so that inside each region the plant with the element is linear and time-invariant.

:class:`FreePlay` is the actuator free play of Eq. (10) (and its trim-shifted form, Eq. 11);
:class:`PiecewiseLinear` is the general law (bilinear stiffness, preloaded springs, stops).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from aeroservo.errors import ModelError

__all__ = ["Element", "FreePlay", "PiecewiseLinear", "Region"]


@dataclass(frozen=True)
class Region:
    """One linear region of an element: ``lower <= s <= upper`` with ``u = slope*s + value``.

    Attributes
    ----------
    lower, upper : bounds of the controlling signal s (units of the plant output); infinite
        for the outer regions.
    slope : K_r, force per unit s (e.g. N m/rad); negative for a restoring spring.
    value : u_0,r, the force of the region's affine law extended to s = 0 (e.g. N m).
    """

    lower: float
    upper: float
    slope: float
    value: float

    def force(self, s: float | np.ndarray) -> float | np.ndarray:
        """u = K_r s + u_0,r."""
        return self.slope * s + self.value


def _name(owner: str, what: str, value: object) -> str:
    if not isinstance(value, str) or not value:
        raise ModelError(f"{owner}: {what} must be a non-empty signal name, got {value!r}")
    return value


def _finite(owner: str, what: str, value: object) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float | np.integer | np.floating):
        raise ModelError(f"{owner}: {what} must be a real number, got {value!r}")
    out = float(value)
    if not math.isfinite(out):
        raise ModelError(f"{owner}: {what} must be finite, got {out}")
    return out


class _PiecewiseLaw:
    """Shared behaviour of the elements: regions and evaluation of u = f(s).

    Subclasses provide ``output``, ``input``, ``command``, ``breakpoints``, ``slopes`` and
    ``values`` (tuples of floats, ``len(slopes) == len(values) == len(breakpoints) + 1``).
    """

    output: str
    input: str
    command: str | None
    breakpoints: tuple[float, ...]
    slopes: tuple[float, ...]
    values: tuple[float, ...]

    @property
    def n_regions(self) -> int:
        """Number R of linear regions."""
        return len(self.slopes)

    @property
    def regions(self) -> tuple[Region, ...]:
        """The R regions, in increasing s."""
        edges = (-math.inf, *self.breakpoints, math.inf)
        return tuple(Region(edges[r], edges[r + 1], self.slopes[r], self.values[r])
                     for r in range(self.n_regions))

    def region_index(self, s: float) -> int:
        """Index of the region holding s (a breakpoint belongs to the region above it)."""
        return int(np.searchsorted(np.asarray(self.breakpoints, float), s, side="right"))

    def force(self, s: float | np.ndarray) -> np.ndarray:
        """u = f(s), evaluated elementwise (units of the plant input)."""
        s_arr = np.asarray(s, dtype=float)
        r = np.searchsorted(np.asarray(self.breakpoints, float), s_arr, side="right")
        return np.asarray(self.slopes)[r] * s_arr + np.asarray(self.values)[r]

    @property
    def label(self) -> str:
        """``"<output> -> <input>"``, for messages and event lists."""
        return f"{self.output} -> {self.input}"


@dataclass(frozen=True)
class PiecewiseLinear(_PiecewiseLaw):
    """A continuous piecewise-linear element :math:`u = f(s)`, :math:`s = y - \\delta_c`.

    In region :math:`r` (between breakpoints :math:`b_r` and :math:`b_{r+1}`, with
    :math:`b_0 = -\\infty`, :math:`b_R = \\infty`)

    .. math::

        u = K_r\\, s + u_{0,r}, \\qquad
        K_{r-1} b_r + u_{0,r-1} = K_r b_r + u_{0,r} \\quad \\text{(continuity)}.

    Parameters
    ----------
    output : name of the plant output y that controls the element (e.g. a hinge rotation).
    input : name of the plant input u that receives the force (e.g. a hinge moment).
    breakpoints : b_1 < ... < b_{R-1}, strictly increasing, in units of y (may be empty:
        a linear element).
    slopes : K_0 ... K_{R-1}, one per region (input units per output unit).
    values : u_0,0 ... u_0,R-1, the intercepts of the regions' affine laws; continuity at the
        breakpoints is checked (relative 1e-9). :meth:`from_points` builds them from the
        forces at the breakpoints.
    command : optional name of the signal :math:`\\delta_c` subtracted from y (Eq. 8): a
        plant output, or an external signal given in ``simulate(..., inputs=...)``.
    """

    output: str
    input: str
    breakpoints: tuple[float, ...]
    slopes: tuple[float, ...]
    values: tuple[float, ...]
    command: str | None = None

    def __post_init__(self) -> None:
        owner = "PiecewiseLinear"
        object.__setattr__(self, "output", _name(owner, "output", self.output))
        object.__setattr__(self, "input", _name(owner, "input", self.input))
        if self.command is not None:
            object.__setattr__(self, "command", _name(owner, "command", self.command))
        owner = f"PiecewiseLinear({self.output} -> {self.input})"
        bps = tuple(_finite(owner, f"breakpoints[{i}]", b)
                    for i, b in enumerate(np.atleast_1d(self.breakpoints).tolist()))
        slopes = tuple(_finite(owner, f"slopes[{i}]", k)
                       for i, k in enumerate(np.atleast_1d(self.slopes).tolist()))
        values = tuple(_finite(owner, f"values[{i}]", v)
                       for i, v in enumerate(np.atleast_1d(self.values).tolist()))
        for i in range(1, len(bps)):
            if not bps[i] > bps[i - 1]:
                raise ModelError(f"{owner}: breakpoints must be strictly increasing, got "
                                 f"breakpoints[{i - 1}] = {bps[i - 1]} >= breakpoints[{i}] = "
                                 f"{bps[i]}")
        if len(slopes) != len(bps) + 1 or len(values) != len(bps) + 1:
            raise ModelError(f"{owner}: {len(bps)} breakpoints need {len(bps) + 1} slopes and "
                             f"values, got {len(slopes)} and {len(values)}")
        for i, b in enumerate(bps):
            below = slopes[i] * b + values[i]
            above = slopes[i + 1] * b + values[i + 1]
            scale = max(abs(slopes[i] * b), abs(values[i]), abs(slopes[i + 1] * b),
                        abs(values[i + 1]))
            if abs(below - above) > 1e-9 * scale:
                raise ModelError(f"{owner}: discontinuous at breakpoint {b}: {below} from "
                                 f"below, {above} from above (the law must be continuous)")
        object.__setattr__(self, "breakpoints", bps)
        object.__setattr__(self, "slopes", slopes)
        object.__setattr__(self, "values", values)

    @classmethod
    def from_points(cls, output: str, input: str, breakpoints: Sequence[float],
                    forces: Sequence[float], slope_below: float, slope_above: float, *,
                    command: str | None = None) -> PiecewiseLinear:
        """The law through the points (b_i, u_i), extended with the given outer slopes.

        The interior slopes are :math:`K_r = (u_{r+1} - u_r) / (b_{r+1} - b_r)`. With no
        breakpoints, ``forces`` holds one value: u at s = 0, and the two slopes must agree.
        """
        b = [float(v) for v in np.atleast_1d(breakpoints).tolist()]
        u = [float(v) for v in np.atleast_1d(forces).tolist()]
        owner = f"PiecewiseLinear.from_points({output} -> {input})"
        if not b:
            if len(u) != 1 or slope_below != slope_above:
                raise ModelError(f"{owner}: without breakpoints give one force (u at s = 0) "
                                 "and equal slopes")
            return cls(output, input, (), (float(slope_below),), (u[0],), command)
        if len(u) != len(b):
            raise ModelError(f"{owner}: {len(b)} breakpoints but {len(u)} forces")
        for i in range(1, len(b)):
            if not b[i] > b[i - 1]:
                raise ModelError(f"{owner}: breakpoints must be strictly increasing, got "
                                 f"{b[i - 1]} then {b[i]}")
        slopes = [float(slope_below)]
        slopes += [(u[i + 1] - u[i]) / (b[i + 1] - b[i]) for i in range(len(b) - 1)]
        slopes.append(float(slope_above))
        values = [u[0] - slopes[0] * b[0]]
        values += [u[i] - slopes[i + 1] * b[i] for i in range(len(b))]
        return cls(output, input, tuple(b), tuple(slopes), tuple(values), command)


@dataclass(frozen=True)
class FreePlay(_PiecewiseLaw):
    """Actuator free play (Eq. 10 of the reference paper, in physical form).

    With :math:`\\sigma = s - \\delta_o` (``offset``), half-gap :math:`\\delta_f` (``gap``)
    and actuator stiffness :math:`k_\\theta` (``stiffness``):

    .. math::

        u = \\begin{cases}
            -k_\\theta (\\sigma + \\delta_f) + P & \\sigma < -\\delta_f \\\\
            P & -\\delta_f \\le \\sigma \\le \\delta_f \\\\
            -k_\\theta (\\sigma - \\delta_f) + P & \\sigma > \\delta_f
        \\end{cases}

    i.e. :math:`u = -k_\\theta(\\sigma - \\operatorname{sign}(\\sigma)\\,\\delta_f) + P` outside
    the gap, with :math:`P` the ``preload`` (a constant force in every region).

    **Relation to the paper's factor 1/2.** Eq. (10) reads
    :math:`M_r = -k_\\theta(\\delta_{s_r} \\mp \\delta_{f_r})/2`: its input moments are the
    half-model generalized forces. aeroservo's plants take the *physical* hinge moments
    (inputs ``M_right``, ``M_left`` of :func:`aeroservo.ase.asymmetric_plant`) and carry the
    1/2 in their B matrix, so this element returns the physical moment, without the 1/2.

    Parameters
    ----------
    output : plant output y read by the element (e.g. ``"delta_a_right"``, rad).
    input : plant input receiving the moment (e.g. ``"M_right"``, N m).
    stiffness : k_theta >= 0 (N m/rad), the nominal actuator stiffness.
    gap : half-gap delta_f >= 0 (rad); 0 gives the linear connected spring, a gap much larger
        than the motion the linear disconnected system.
    offset : centre delta_o of the free-play zone in s (rad); Eq. (11) uses
        ``offset = -delta_t``.
    preload : constant force P (N m); Eq. (11) uses ``preload = k_theta (delta_t + delta_f)``.
    command : optional actuator output delta_c subtracted from y (Eq. 8): a plant output or
        an external signal of ``simulate(..., inputs=...)``.
    """

    output: str
    input: str
    stiffness: float
    gap: float
    offset: float = 0.0
    preload: float = 0.0
    command: str | None = None

    def __post_init__(self) -> None:
        owner = "FreePlay"
        object.__setattr__(self, "output", _name(owner, "output", self.output))
        object.__setattr__(self, "input", _name(owner, "input", self.input))
        if self.command is not None:
            object.__setattr__(self, "command", _name(owner, "command", self.command))
        owner = f"FreePlay({self.output} -> {self.input})"
        k = _finite(owner, "stiffness", self.stiffness)
        gap = _finite(owner, "gap", self.gap)
        if k < 0.0:
            raise ModelError(f"{owner}: stiffness must be >= 0, got {k}")
        if gap < 0.0:
            raise ModelError(f"{owner}: gap (half free-play delta_f) must be >= 0, got {gap}")
        object.__setattr__(self, "stiffness", k)
        object.__setattr__(self, "gap", gap)
        object.__setattr__(self, "offset", _finite(owner, "offset", self.offset))
        object.__setattr__(self, "preload", _finite(owner, "preload", self.preload))

    @classmethod
    def trimmed(cls, output: str, input: str, stiffness: float, gap: float, trim: float, *,
                preload: float = 0.0, command: str | None = None) -> FreePlay:
        """Free play about a trimmed position (Eq. 11, physical form).

        The maneuver starts from the 1-g trim with the spring deformation (relative to the
        middle of the gap) at :math:`\\delta_t`; s is measured from it and the moment from the
        trim moment :math:`u_t = u(\\delta_t)` of the law of Eq. (10), i.e.
        ``FreePlay(offset=-trim, preload=-u_t)``, so that s = 0 gives zero force.

        ``preload`` is the constant hinge moment :math:`P` (N m) of the *total* law about
        the neutral position (Eq. 10 with ``preload=P``: a preload spring or bias moment that
        the 1-g trim included, which sets :math:`\\delta_t`). The deviation law is the total
        law about the trimmed state, :math:`u(\\delta_t + s) - u(\\delta_t)`; a constant
        moment present in both terms cancels, so :math:`P` enters only through
        :math:`\\delta_t` (and which side of the gap the trim is on) and the law below holds
        for any :math:`P` (the deviation force is still zero at s = 0). With the
        actuator loaded on the negative side (:math:`\\delta_t < -\\delta_f`, the paper's case)
        this is (:math:`k = k_\\theta`, :math:`\\delta_f` = ``gap``)

        .. math::

            u = \\begin{cases}
                -k s & s < -\\delta_t - \\delta_f \\\\
                k(\\delta_t + \\delta_f) & -\\delta_t - \\delta_f \\le s \\le
                -\\delta_t + \\delta_f \\\\
                -k (s - 2\\delta_f) & s > -\\delta_t + \\delta_f
            \\end{cases}

        (the paper prints the middle value as :math:`k_\\theta(\\delta_t - \\delta_f)/2`;
        continuity with the outer branches requires :math:`+\\delta_f`); loaded on the
        positive side (:math:`\\delta_t > \\delta_f`) the mirror image,
        :math:`-k(s + 2\\delta_f)`, :math:`k(\\delta_t - \\delta_f)`, :math:`-k s`; inside the
        gap the preload is zero.
        """
        _finite(f"FreePlay.trimmed({output} -> {input})", "preload", preload)
        k = float(stiffness)
        d_t, g = float(trim), float(gap)
        # the total law's constant P cancels in u(delta_t + s) - u(delta_t): u_t is the
        # spring's part alone, so P = 0 and P != 0 build the same deviation law
        if d_t > g:
            u_t = -k * (d_t - g)
        elif d_t < -g:
            u_t = -k * (d_t + g)
        else:
            u_t = 0.0
        return cls(output, input, k, gap, offset=-d_t, preload=-u_t, command=command)

    @property
    def breakpoints(self) -> tuple[float, ...]:  # type: ignore[override]
        """(offset - gap, offset + gap); empty when gap = 0 (one linear region)."""
        if self.gap == 0.0:
            return ()
        return (self.offset - self.gap, self.offset + self.gap)

    @property
    def slopes(self) -> tuple[float, ...]:  # type: ignore[override]
        """(-k, 0, -k), or (-k,) when gap = 0."""
        k = self.stiffness
        return (-k,) if self.gap == 0.0 else (-k, 0.0, -k)

    @property
    def values(self) -> tuple[float, ...]:  # type: ignore[override]
        """Intercepts (k (offset - gap) + P, P, k (offset + gap) + P)."""
        k, p = self.stiffness, self.preload
        if self.gap == 0.0:
            return (k * self.offset + p,)
        return (k * (self.offset - self.gap) + p, p, k * (self.offset + self.gap) + p)

    def as_piecewise(self) -> PiecewiseLinear:
        """The same law as a :class:`PiecewiseLinear`."""
        return PiecewiseLinear(self.output, self.input, self.breakpoints, self.slopes,
                               self.values, self.command)


#: any element accepted by :func:`aeroservo.nonlinear.simulate`
Element = FreePlay | PiecewiseLinear
