"""Exact Theodorsen unsteady aerodynamics of the 2-D typical section, and strip theory.

Incompressible, inviscid, thin-airfoil theory for small harmonic motion of a flat plate with a
trailing-edge flap (Theodorsen 1935 [1]_; Bisplinghoff, Ashley & Halfman 1955 [2]_, ch. 5;
Hodges & Pierce 2011 [3]_, ch. 5).

Conventions (the typical section)
---------------------------------
Lengths are in metres, angles in radians. ``b`` is the semi-chord; positions along the chord
are measured from mid-chord, positive aft, in semi-chords: the elastic axis (pitch axis) is at
``x = a b`` and the flap hinge at ``x = c b``, ``-1 < c < 1``. The degrees of freedom are, as in
Theodorsen and Hodges & Pierce,

* ``h``     plunge of the elastic axis, metres, **positive down**;
* ``alpha`` pitch about the elastic axis, radians, **positive nose up**;
* ``beta``  flap rotation about the hinge relative to the chord, radians, **positive trailing
  edge down**.

The upward displacement of the mean line is therefore

.. math::

    z(x, t) = -h - (x - a b)\\,\\alpha - (x - c b)\\,\\beta\\, H(x - c b).

The generalized forces are work-conjugate to ``(h, alpha, beta)``, with :math:`\\Delta p` the
upward pressure jump,

.. math::

    \\delta W = \\int_{-b}^{b} \\Delta p\\, \\delta z\\, dx
             = P\\,\\delta h + M_\\alpha\\,\\delta\\alpha + M_\\beta\\,\\delta\\beta,

so

* ``P = -L``  force per unit span, N/m, positive down (``L`` is the lift, positive up);
* ``M_alpha`` moment about the elastic axis per unit span, N m/m, positive nose up;
* ``M_beta``  hinge moment per unit span, N m/m, positive trailing edge down.

For harmonic motion :math:`x(t) = \\operatorname{Re}(\\hat x e^{i\\omega t})` at airspeed ``V``,
with reduced frequency :math:`k = \\omega b / V` and dynamic pressure :math:`q = \\rho V^2/2`,

.. math::

    \\{P, M_\\alpha, M_\\beta\\}^T = q\\, Q(ik)\\, \\{h, \\alpha, \\beta\\}^T,

so that the aeroelastic equations of the section read :math:`M \\ddot x + K x = q\\, Q(ik)\\, x`.
Units of :math:`Q`: ``Q[h, h]`` is dimensionless, ``Q[h, alpha]``, ``Q[h, beta]``,
``Q[alpha, h]`` and ``Q[beta, h]`` are in metres, the angle-angle entries in square metres.

To use these matrices with the project's body axes (x aft, y right, z up) on a strip whose
chord is along x: ``h = -u_z`` at the elastic axis, ``alpha = +r_y`` (nose up) and ``beta`` is
a positive rotation about the hinge line directed along +y; the generalized forces are then
``F_z = -P``, ``M_y = M_alpha``.

References
----------
.. [1] T. Theodorsen, "General theory of aerodynamic instability and the mechanism of
   flutter", NACA Report 496, 1935.
.. [2] R. L. Bisplinghoff, H. Ashley and R. L. Halfman, *Aeroelasticity*, Addison-Wesley, 1955,
   chapter 5.
.. [3] D. H. Hodges and G. A. Pierce, *Introduction to Structural Dynamics and Aeroelasticity*,
   2nd ed., Cambridge University Press, 2011, chapter 5.
"""


# A package of one concept per module: function (C(k)), flap (T1 ... T14), section (the
# typical section's Q(ik)), strips (strip theory), checks (input checks).
# (the array aliases FloatArray, ComplexArray stay importable from here)
from aeroservo.aero.theodorsen.checks import ComplexArray, FloatArray  # noqa: F401
from aeroservo.aero.theodorsen.flap import FlapCoefficients, flap_coefficients
from aeroservo.aero.theodorsen.function import theodorsen_function
from aeroservo.aero.theodorsen.section import TheodorsenSection, section_matrix
from aeroservo.aero.theodorsen.strips import StripSet, strip_matrices

__all__ = [
    "FlapCoefficients",
    "StripSet",
    "TheodorsenSection",
    "flap_coefficients",
    "section_matrix",
    "strip_matrices",
    "theodorsen_function",
]
