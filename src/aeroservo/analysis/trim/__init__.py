r"""Modal static trim of a free flexible aircraft with piecewise-linear actuators (free play).

The steady (k = 0) form of the modal equations of motion of Eq. (6) of the reference paper,
with the physical-sign generalized aerodynamic forces of :mod:`aeroservo.ase.plant` (modal
force :math:`q\,Q(ik)\,\xi`) and the direct-force actuator inputs of Sec. III, is

.. math::

    K_{hh}\,\xi = q\,Q_{hh}(0)\,\xi + q\,Q_{hc}(0)\,\delta_c + F_g
                  + \sum_a f_a\,\phi_{sh,a}^T M_a ,                                      \qquad (T1)

with :math:`K_{hh}` the generalized stiffness *without* the actuator springs,
:math:`Q(0)` the steady GAFs (their modal rows; control columns :math:`\delta_c`, e.g. the
stabilizer), :math:`F_g = \Phi_{gh}^T M_{gg}\,\mathbf g` the modal gravity load of the physical
mass (the fictitious masses of Eq. (1) only shape the basis; the cleaned basis of Eqs. (2)-(5)
is mass-normalized with the physical mass), :math:`\phi_{sh,a}` the modal row of actuator
``a`` (hinge rotation :math:`\delta_{a} = \phi_{sh,a}\xi`, Eq. 8), :math:`M_a` the physical
hinge moment the actuator exerts on its surface and :math:`f_a` the input factor (1 for a
half model, 1/2 for the asymmetric assembly of Eq. 9, see :mod:`aeroservo.ase.asymmetric`).

Actuator law (Eq. 10 in physical form, :class:`aeroservo.nonlinear.FreePlay`) on the
controlling signal :math:`s = \delta_a - \delta_{cmd}` (Eq. 8, the elastic rotation
:math:`\delta_s` of the actuator relative to its commanded output):

.. math::

    M = \begin{cases} -k_\theta (s + \delta_f) & s < -\delta_f \quad\text{(below)}\\
                      0 & |s| \le \delta_f \quad\text{(inside)}\\
                      -k_\theta (s - \delta_f) & s > \delta_f \quad\text{(above)}
        \end{cases}

and :math:`M = -k_\theta s` without free play (``gap=None``), plus in every region the
actuator's constant preload :math:`P` (``TrimActuator.preload``, N m: a preload spring or bias
moment; 0 by default). In each region the law is affine, :math:`M = -k_r (s - c_r) + P`, so
(T1) is linear; :func:`trim` solves it for every
combination of regions and keeps the combination whose solution lies in its own regions
(the piecewise-linear equilibrium is exact, no iteration).

Rigid-body motions. The rigid-body modes of a free-free solution are arbitrary combinations
of the rigid motions; they are identified by their g-set shapes: the modal vector
:math:`T_j` of rigid motion :math:`R_j` solves :math:`\Phi_{gh} T_j = R_j`
(:func:`rigid_body_directions`), and the rigid amplitudes of a modal displacement are
:math:`a = (T^T M_{hh} T)^{-1} T^T M_{hh}\,\xi` (mean axes: the elastic part is
mass-orthogonal to every rigid motion). Projected on :math:`T_j`, (T1) is the resultant of
the loads along :math:`R_j` (:math:`T_j^T\Phi_{gh}^T f = R_j^T f`): the plunge equation
states lift = weight, the pitch equation zero pitching moment about the reference point.
The rigid displacements that statics does not determine -- those without aerodynamic
stiffness, e.g. the plunge and surge positions of an aircraft in level flight (a uniform
translation changes no downwash, and the gravity field is uniform) -- are set to zero by
constraint rows (``fixed``); the surge equation itself is then identically satisfied (DLM
forces are normal to the flat panels, gravity is vertical). The unknowns are the remaining
modal displacements (the rigid pitch attitude, i.e. the angle of attack, and the elastic
modes) and the trim controls; the stacked system is solved in the least-squares sense and
accepted only with full column rank and a residual at round-off (a consistent, exactly
solved system).

Differential command. Actuators with different free-play gaps (or laws) sit at different
positions in a trim where they are commanded alike, which leaves a rolling moment that no
unknown above balances (an asymmetric assembly fixes the roll angle, which has no static
stiffness, and the rolling-moment equation then has no free unknown). ``differential``
adds the unknown :math:`\delta_{diff}` of an antisymmetric command: actuator ``a`` is
commanded :math:`\delta_{cmd,a} + \sigma_a\delta_{diff}` (:math:`\sigma_a` = +1 right,
-1 left), which in a closed roll-rate loop is what the controller's integrator holds at zero
roll rate. It enters (T1) through the actuator moments, and the rolling-moment equation
(the projection of (T1) on the roll motion) determines it. Where no actuator of the
combination has stiffness (every one inside its zone) the command has no effect and
:math:`\delta_{diff} = 0` is taken; equal actuators give :math:`\delta_{diff} = 0` to
rounding.
"""

from aeroservo.analysis.trim.solve import ActuatorTrim, TrimResult, trim
from aeroservo.analysis.trim.statics import (
    RIGID_COMPONENTS,
    STANDARD_GRAVITY,
    StaticModel,
    TrimActuator,
    modal_gravity,
    rigid_body_directions,
)

__all__ = [
    "RIGID_COMPONENTS",
    "STANDARD_GRAVITY",
    "ActuatorTrim",
    "StaticModel",
    "TrimActuator",
    "TrimResult",
    "modal_gravity",
    "rigid_body_directions",
    "trim",
]
