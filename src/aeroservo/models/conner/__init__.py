"""The typical section with flap free play of Conner, Tang, Dowell & Virgin (1997).

A rigid airfoil of semi-chord ``b`` on a plunge spring and a pitch spring at the elastic axis,
with a trailing-edge flap on a hinge spring that has free play, in incompressible flow (the
wind-tunnel model of Conner et al. [1]_; Tang, Conner & Dowell [2]_). It is built with exactly
the machinery of the aircraft (reference paper, Eqs. 6-11): Theodorsen's exact aerodynamic
matrix (:class:`~aeroservo.aero.theodorsen.TheodorsenSection`), a rational approximation of
it (Eq. 7, :mod:`aeroservo.rfa`), the direct-force plant of Eq. (6)
(:func:`~aeroservo.ase.plant.aeroelastic_plant`) with the hinge moment ``M_flap`` as input
and the flap rotation ``delta_flap`` as output, and the free play as a nonlinear feedback
element (:class:`~aeroservo.nonlinear.FreePlay`, Eq. 10) around the *disconnected* plant.

Equations of motion
-------------------
Degrees of freedom :math:`x = \\{h, \\alpha, \\beta\\}` with the signs of
:mod:`aeroservo.aero.theodorsen`: plunge of the elastic axis positive down (m), pitch nose up
and flap rotation relative to the wing trailing edge down (rad). Per unit span,

.. math::

    M\\ddot x + B\\dot x + K x = q\\,Q(ik)\\,x + \\{0, 0, 1\\}^T M_{flap},

.. math::

    M = \\begin{bmatrix} m_t & S_\\alpha & S_\\beta \\\\
          S_\\alpha & I_\\alpha & I_\\beta + b(c - a) S_\\beta \\\\
          S_\\beta & I_\\beta + b(c - a) S_\\beta & I_\\beta \\end{bmatrix},
    \\qquad K = \\mathrm{diag}(K_h, K_\\alpha, K_\\beta),

the mass matrix of Theodorsen & Garrick [3]_ (their Eq. 1 with
:math:`S_\\alpha = m b x_\\alpha`, :math:`S_\\beta = m b x_\\beta`,
:math:`I_\\beta + b(c - a)S_\\beta = m b^2 [r_\\beta^2 + (c - a)x_\\beta]`, as in
:class:`~aeroservo.models.typical_section.TypicalSection`) and of Conner et al. [1]_ (their
Eq. 1), except that the plunge inertia is the *total* plunging mass :math:`m_t` (wing, flap
and the supports that move with them in the tunnel), while the static unbalances
:math:`S_\\alpha, S_\\beta` and inertias are those of the wing and flap alone (Conner et al.,
Table 1; Tang et al. [2]_).

Damping. Conner et al. give modal damping ratios :math:`\\zeta_h, \\zeta_\\alpha,
\\zeta_\\beta` measured on the uncoupled degrees of freedom; the damping is viscous, per
degree of freedom,
:math:`B = \\mathrm{diag}(2\\zeta_i\\sqrt{K_{ii} M_{ii}}) = \\mathrm{diag}(2\\zeta_i
\\omega_i M_{ii})` with the *connected* uncoupled frequencies
:math:`\\omega_i = \\sqrt{K_{ii}/M_{ii}}` (4.59, 8.38 and 17.4 Hz). The flap's viscous damping
is a property of its hinge bearing: it stays the same inside the free-play zone, where the
spring force vanishes, so :math:`B` is built once from the connected stiffness and used for
the connected, the disconnected and the free-play plants alike (the plant's own
``damping=`` option would derive :math:`\\omega_\\beta` from the disconnected stiffness, i.e.
zero, and drop the flap damping).

Coordinates (a documented choice). The "modal" basis of the plant is the physical one: the
generalized coordinates :math:`\\xi` are :math:`(h, \\alpha, \\beta)` themselves, with
:math:`M_{hh} = M` and :math:`K_{hh} = \\mathrm{diag}(K_h, K_\\alpha, 0)` (flap spring
removed: the *disconnected* basis, the soft-actuator basis of the reference paper). The
basis's shapes map them onto two nodes (body axes x aft, y right, z up): node 1 on the
elastic axis (:math:`t_z = -h`, :math:`r_y = \\alpha`) and node 2 on the hinge line
(:math:`t_z = -h - (c - a) b\\,\\alpha`, :math:`r_y = \\alpha + \\beta`, the flap's absolute
rotation); the flap spring ``flap`` is the relative rotation :math:`r_{y,2} - r_{y,1} =
\\beta`. Its eigenvalues are those of the pencil :math:`(K_{hh}, M_{hh})` (the plant uses them
only to check the reduced-frequency range).

Plants. ``plant(V, "disconnected")`` is Eq. (6) of this basis with input ``M_flap``;
``plant(V, "connected")`` closes it with the nominal spring,
:math:`M_{flap} = -K_\\beta\\,\\delta_{flap}` (Eq. 10 with zero free play), and the free-play
system is the disconnected plant with :meth:`ConnerSection.freeplay`,
:math:`M_{flap} = -K_\\beta(\\beta \\mp \\delta)` outside the gap :math:`|\\beta| \\le \\delta`,
0 inside; with a flap *preload* :math:`P` (``preload``, N m per metre of span like
``M_flap`` and every force of the section, positive in the sense of :math:`\beta`: a preload
spring or bias moment on the flap) :math:`P` is added in every region (Eq. 10 with preload),
so a large enough :math:`|P|` holds the flap against one side of its gap. The outputs are
``h`` (m, down), ``alpha``, ``beta`` (rad), their rates
``h_dot``, ``alpha_dot``, ``beta_dot`` and ``delta_flap`` (= beta, the free-play element's
controlling signal).

Aerodynamics. Theodorsen's matrix is :math:`Q(ik) = Q_{nc}(ik) + C(k)\\,r\\,s^T(ik)`: a
quadratic polynomial in :math:`ik` (non-circulatory) plus Theodorsen's function times a
rank-one matrix (circulatory lift at the quarter chord times the three-quarter-chord
downwash, Theodorsen 1935). A rational approximation whose lag states are shared by all
terms (Karpel's Minimum-State method, :class:`~aeroservo.rfa.MinimumState`) therefore
represents it with as many lag states as roots, which is what R. T. Jones' two-lag
approximation of :math:`C(k)` does in Conner's own model; Roger's method would need three
states per root (one per column) for the same accuracy. The default is
:data:`RFA_METHOD` (4 lag states, k = 0 matched exactly), fitted on
:math:`0 \\le k \\le k_{max}` with :math:`k_{max}` chosen so that every structural mode
stays inside the fitted range with a margin over the model's speed range (see
:func:`fit_k_max`).

Describing function. :meth:`ConnerSection.harmonic_plant` is the section as a
harmonic-balance plant (:class:`~aeroservo.analysis.harmonic.HarmonicPlant`) on the exact
Theodorsen matrix (:mod:`aeroservo.models.conner.harmonic`) or on the RFA; the general
solver (:mod:`aeroservo.analysis.harmonic`: one or several harmonics, continuation in speed,
folds, stability) runs on it, and :meth:`ConnerSection.cycle_state` turns a cycle into a
state of the RFA plant to start :meth:`ConnerSection.simulate` on it.
:meth:`ConnerSection.harmonic_balance` and :meth:`ConnerSection.equivalent_flutter` are the
first-harmonic balance of the free-play section (the spring replaced by its describing
function :func:`freeplay_describing_function`) through that solver: an independent check of
the simulated limit cycles (no RFA, no time integration). The flutter speed of the
equivalent linear system first falls with the equivalent flap stiffness N (from the
K_beta = 0 flutter point, 6.73 m/s, 4.21 Hz, to a fold at 3.82 m/s, N = 0.05 K_beta,
4.50 Hz), then rises: the stable cycles, with N above the fold's, are at 4.5-5 Hz on the
low-frequency branch, and a small disturbance grows into one only above 6.73 m/s
(bistability below).

References
----------
.. [1] M. D. Conner, D. M. Tang, E. H. Dowell and L. N. Virgin, "Nonlinear behavior of a
   typical airfoil section with control surface freeplay: a numerical and experimental
   study", Journal of Fluids and Structures 11 (1997) 89-109.
.. [2] D. M. Tang, M. D. Conner and E. H. Dowell, "Reduced-order aerodynamic model and its
   application to a nonlinear aeroelastic system", Journal of Aircraft 35(2), 1998; and
   AIAA Journal 36(7), 1998.
.. [3] T. Theodorsen and I. E. Garrick, "Mechanism of flutter: a theoretical and experimental
   investigation of the flutter problem", NACA Report 685, 1940.
.. [4] M. Karpel, "Design for active flutter suppression and gust alleviation using
   state-space aeroelastic modeling", Journal of Aircraft 19(3), 1982.
"""


# A package of one concept per module: parameters (ConnerParameters, the names, fit_k_max),
# describing_function (the free play's describing function, HarmonicBalanceLCO), harmonic
# (the exact-Theodorsen harmonic-balance plant), section (ConnerSection, build_conner and the
# model defaults).
from aeroservo.models.conner.describing_function import (
    HarmonicBalanceLCO,
    freeplay_amplitude_ratio,
    freeplay_describing_function,
)
from aeroservo.models.conner.parameters import (  # noqa: F401
    DOFS,
    FLAP,
    FREQUENCY_MARGIN,
    SPEED_RANGE,
    Actuator,
    ConnerParameters,
    FloatArray,
    default_parameters_path,
    fit_k_max,
)
from aeroservo.models.conner.section import (  # noqa: F401
    DISTURBANCE,
    DURATION,
    N_FIT,
    NODE_EA,
    NODE_HINGE,
    RFA_METHOD,
    TIME_STEP,
    ConnerSection,
    build_conner,
)

__all__ = [
    "DISTURBANCE",
    "DOFS",
    "DURATION",
    "RFA_METHOD",
    "SPEED_RANGE",
    "TIME_STEP",
    "ConnerParameters",
    "ConnerSection",
    "HarmonicBalanceLCO",
    "build_conner",
    "default_parameters_path",
    "fit_k_max",
    "freeplay_amplitude_ratio",
    "freeplay_describing_function",
]
