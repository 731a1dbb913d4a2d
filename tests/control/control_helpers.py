"""Helpers of the control tests: a small asymmetric toy plant with the UAV plant's signal
names (actuator ``aileron``: ``M_aileron_right``, ``delta_a_aileron_right``, ...; fast
tests), and the UAV's asymmetric plant at 25 m/s (slow tests, built once).

(A module, not a conftest.py: other test modules import the root conftest by name.)"""

from __future__ import annotations

import functools
import warnings

import numpy as np

from aeroservo.ase.statespace import StateSpaceModel
from aeroservo.errors import ExtrapolationWarning

#: toy actuator spring (N m/rad)
K_THETA = 30.0


def toy_plant(sigma_sym: float = 0.05) -> StateSpaceModel:
    """Two ailerons (inertia 1e-3 kg m^2, soft spring 1e-3 N m/rad, hinge damping), a rigid
    roll degree of freedom (roll damping 10 1/s, aileron power 50 1/s^2 per rad of
    antisymmetric rotation), one lightly damped antisymmetric flexible mode (60 rad/s, 2 %)
    seen by the roll-rate sensor, and a symmetric unstable mode h (growth ``sigma_sym``)
    that only the symmetric aileron rotation and the stabilizer excite.

    States: delta_r, delta_r_dot, delta_l, delta_l_dot, phi, p, q, q_dot, h."""
    j, ks, ch = 1e-3, 1e-3, 5e-3
    lp, ld = 10.0, 50.0
    wf, zf, ff = 60.0, 0.02, 200.0
    a = np.zeros((9, 9))
    b = np.zeros((9, 3))
    for i, col in ((0, 0), (2, 1)):
        a[i, i + 1] = 1.0
        a[i + 1, i] = -ks / j
        a[i + 1, i + 1] = -ch / j
        b[i + 1, col] = 1.0 / j
    a[4, 5] = 1.0
    a[5, 5] = -lp
    a[5, 0], a[5, 2] = ld, -ld
    a[6, 7] = 1.0
    a[7, 6], a[7, 7] = -wf * wf, -2.0 * zf * wf
    a[7, 0], a[7, 2] = ff, -ff
    a[8, 8] = sigma_sym
    a[8, 0] = a[8, 2] = 1.0
    b[8, 2] = 0.5  # stabilizer
    c = np.zeros((6, 9))
    d = np.zeros((6, 3))
    c[0, 0] = 1.0
    c[1, 2] = 1.0
    c[2, 5], c[2, 7] = 1.0, 0.05
    c[3, 0], d[3, 0] = 0.2, -0.01  # hinge moments with a feedthrough of the input moment
    c[4, 2], d[4, 1] = 0.2, -0.01
    c[5, 8] = 1.0
    return StateSpaceModel(a, b, c, d,
                           states=["d_r", "d_r_dot", "d_l", "d_l_dot", "phi", "p", "q",
                                   "q_dot", "h"],
                           inputs=["M_aileron_right", "M_aileron_left", "stabilizer"],
                           outputs=["delta_a_aileron_right", "delta_a_aileron_left",
                                    "roll_rate", "HM_aileron_right", "HM_aileron_left", "h"],
                           name="toy")


@functools.cache
def uav_plant_25() -> tuple[StateSpaceModel, float]:
    """The UAV's asymmetric plant at 25 m/s, sea level, actuators disconnected
    (Minimum-State aerodynamics), and the nominal actuator stiffness (N m/rad)."""
    from aeroservo.ase.plants import aircraft_plants
    from conftest import _uav

    uav = _uav()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ExtrapolationWarning)
        plant = aircraft_plants(uav, rfa="minimum_state").asymmetric(25.0, "disconnected")
    return plant, uav.actuator("aileron").k_nominal
