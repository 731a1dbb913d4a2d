"""Physical parameters of Conner's section (:class:`ConnerParameters`, read from the packaged
``conner1997/parameters.toml``), the names of its degrees of freedom and spring, and the
fitted reduced-frequency range (:func:`fit_k_max`). Equations in :mod:`aeroservo.models.conner`."""

from __future__ import annotations

import dataclasses
import math
import os
import tomllib
from dataclasses import dataclass
from pathlib import Path
from typing import Literal

import numpy as np
import scipy.linalg
from numpy.typing import NDArray

from aeroservo._checks import positive_number, real_number
from aeroservo._data import data_path
from aeroservo.errors import ModelError

FloatArray = NDArray[np.float64]
Actuator = Literal["connected", "disconnected"]

#: the degrees of freedom (and plant output names), in order
DOFS = ("h", "alpha", "beta")
#: name of the flap hinge spring: plant input ``M_flap``, output ``delta_flap``
FLAP = "flap"
#: airspeeds the model is meant for, m/s (the experiment spans about 5.5-22 m/s)
SPEED_RANGE = (3.0, 30.0)
#: the fitted k covers this multiple of the highest connected in-vacuo frequency at the
#: lowest speed of SPEED_RANGE
FREQUENCY_MARGIN = 1.5


def default_parameters_path() -> Path:
    """``conner1997/parameters.toml`` of the validation data packaged with aeroservo
    (:func:`aeroservo._data.data_path`)."""
    return data_path("conner1997", "parameters.toml")


@dataclass(frozen=True)
class ConnerParameters:
    """Physical parameters of Conner's section, per unit span, SI units (angles in rad).

    Attributes
    ----------
    b : semi-chord, m.
    a : elastic axis aft of mid-chord, semi-chords.
    c : hinge line aft of mid-chord, semi-chords.
    m_t : total plunging mass, kg/m.
    S_alpha, S_beta : static unbalances about the elastic axis and the hinge, kg m/m
        (positive: centre of mass aft).
    I_alpha, I_beta : inertias about the elastic axis and the hinge, kg m^2/m.
    K_h, K_alpha, K_beta : spring stiffnesses, N/m/m and N m/rad/m (K_beta outside the gap).
    zeta_h, zeta_alpha, zeta_beta : damping ratios of the uncoupled degrees of freedom.
    delta : free-play half-gap, rad (the total gap is 2 delta).
    rho : air density, kg/m^3.
    """

    b: float
    a: float
    c: float
    m_t: float
    S_alpha: float
    S_beta: float
    I_alpha: float
    I_beta: float
    K_h: float
    K_alpha: float
    K_beta: float
    zeta_h: float
    zeta_alpha: float
    zeta_beta: float
    delta: float
    rho: float

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):
            object.__setattr__(self, f.name, real_number(f"ConnerParameters.{f.name}",
                                                         getattr(self, f.name)))
        for name in ("b", "m_t", "I_alpha", "I_beta", "K_h", "K_alpha", "K_beta", "rho"):
            positive_number(f"ConnerParameters.{name}", getattr(self, name))
        for name in ("zeta_h", "zeta_alpha", "zeta_beta", "delta"):
            if getattr(self, name) < 0.0:
                raise ModelError(f"ConnerParameters.{name}: expected a value >= 0, got "
                                 f"{getattr(self, name)}")
        if not -1.0 <= self.a <= 1.0:
            raise ModelError(f"ConnerParameters.a: elastic axis must be on the chord "
                             f"(-1 <= a <= 1), got {self.a}")
        if not -1.0 < self.c < 1.0:
            raise ModelError(f"ConnerParameters.c: hinge must satisfy -1 < c < 1, got {self.c}")
        if np.linalg.eigvalsh(self.mass_matrix()).min() <= 0.0:
            raise ModelError("ConnerParameters: the mass matrix is not positive definite "
                             "(check m_t, S_alpha, S_beta, I_alpha, I_beta)")

    @classmethod
    def from_toml(cls, path: str | os.PathLike[str] | None = None) -> ConnerParameters:
        """Read ``[geometry]``, ``[mass]``, ``[stiffness]``, ``[damping]``, ``[freeplay]``
        (``delta_deg``, half-gap in degrees) and ``[air]`` of a ``parameters.toml`` (default
        :func:`default_parameters_path`)."""
        p = Path(path) if path is not None else default_parameters_path()
        try:
            with p.open("rb") as fh:
                data = tomllib.load(fh)
        except (OSError, tomllib.TOMLDecodeError) as exc:
            raise ModelError(f"Conner parameters: cannot read {p}: {exc}") from exc
        wanted = {
            "geometry": ("b", "a", "c"),
            "mass": ("m_t", "S_alpha", "S_beta", "I_alpha", "I_beta"),
            "stiffness": ("K_h", "K_alpha", "K_beta"),
            "damping": ("zeta_h", "zeta_alpha", "zeta_beta"),
            "freeplay": ("delta_deg",),
            "air": ("rho",),
        }
        values: dict[str, object] = {}
        for table, names in wanted.items():
            t = data.get(table)
            if not isinstance(t, dict):
                raise ModelError(f"Conner parameters: {p} has no [{table}] table")
            missing = [n for n in names if n not in t]
            if missing:
                raise ModelError(f"Conner parameters: {p} [{table}] lacks {missing}")
            values.update({n: t[n] for n in names})
        delta_deg = real_number(f"Conner parameters: {p} [freeplay] delta_deg",
                                values.pop("delta_deg"))
        return cls(**values, delta=math.radians(delta_deg))  # type: ignore[arg-type]

    # ----------------------------------------------------------------------------------------
    def mass_matrix(self) -> FloatArray:
        """M of :mod:`aeroservo.models.conner` (Theodorsen & Garrick 1940; Conner et al. 1997)."""
        m_ab = self.I_beta + self.b * (self.c - self.a) * self.S_beta
        return np.array([[self.m_t, self.S_alpha, self.S_beta],
                         [self.S_alpha, self.I_alpha, m_ab],
                         [self.S_beta, m_ab, self.I_beta]])

    def stiffness_matrix(self, actuator: Actuator = "connected") -> FloatArray:
        """diag(K_h, K_alpha, K_beta) connected, diag(K_h, K_alpha, 0) disconnected."""
        kb = self.K_beta if _actuator(actuator) == "connected" else 0.0
        return np.diag([self.K_h, self.K_alpha, kb])

    def uncoupled_frequencies(self) -> FloatArray:
        """Connected uncoupled frequencies :math:`\\sqrt{K_{ii}/M_{ii}}`, rad/s."""
        return np.sqrt(np.diag(self.stiffness_matrix()) / np.diag(self.mass_matrix()))

    def damping_matrix(self) -> FloatArray:
        """:math:`B = \\mathrm{diag}(2\\zeta_i\\omega_i M_{ii})`, the connected uncoupled
        frequencies :math:`\\omega_i` (:mod:`aeroservo.models.conner`), N s/m, N m s/rad per
        span."""
        zeta = np.array([self.zeta_h, self.zeta_alpha, self.zeta_beta])
        return np.diag(2.0 * zeta * self.uncoupled_frequencies() * np.diag(self.mass_matrix()))

    def connected_frequencies_hz(self) -> FloatArray:
        """Coupled in-vacuo natural frequencies of the connected section, Hz, ascending."""
        w2 = scipy.linalg.eigvalsh(self.stiffness_matrix(), self.mass_matrix())
        return np.sqrt(np.maximum(w2, 0.0)) / (2.0 * math.pi)


def _actuator(value: object) -> Actuator:
    if value not in ("connected", "disconnected"):
        raise ModelError(f"actuator {value!r}: expected 'connected' or 'disconnected'")
    return value  # type: ignore[return-value]


def fit_k_max(params: ConnerParameters, speed_range: tuple[float, float] = SPEED_RANGE,
              margin: float = FREQUENCY_MARGIN) -> float:
    """Upper end of the fitted reduced frequencies,
    :math:`k_{max} = 2\\pi\\,(\\text{margin}\\cdot f_{max})\\,b / V_{min}`, with
    :math:`f_{max}` the highest coupled in-vacuo frequency of the connected section (the flap
    mode, 19.4 Hz) and :math:`V_{min}` the lowest speed of ``speed_range``: every structural
    mode of every plant in the speed range (the aerodynamic coupling lowers the flap
    frequency, the free-play plants move between the connected and disconnected ones) lies
    inside the fitted range, with ``margin`` (default 1.5) to spare for the flap's response at
    its own frequency."""
    v_min = positive_number("speed_range[0]", speed_range[0])
    f_max = float(params.connected_frequencies_hz()[-1])
    return 2.0 * math.pi * positive_number("margin", margin) * f_max * params.b / v_min
