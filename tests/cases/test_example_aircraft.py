"""The second example aircraft, written only as a model file (``examples/sailplane.toml``):
a 15 m sailplane with four actuators (inboard and outboard ailerons and split elevators as
mirrored pairs, the rudder a single surface in the plane of symmetry).

* it is physically sensible: mass, CG, first wing bending near 2.5 Hz, first torsion above
  10 Hz, one near-zero mode per disconnected (free-play) surface;
* the fictitious-mass check of the reference paper's Table 1 holds for EVERY actuator in
  every half model it moves in: the one basis with all four fictitious masses, cleaned for
  that actuator's nominal stiffness (the others in free play), gives the direct natural
  frequencies; the same stiffness change applied to a basis without fictitious masses
  cannot give the disconnected surface;
* (slow) its plants build: the asymmetric aircraft has the right and left hinge moments of
  the mirrored actuators and the rudder's as inputs.

Measured (28 modes per half, elastic modes below 40 Hz, FM cleaned vs direct, max relative
frequency error): free play 0.071 % (symmetric), 0.122 % (antisymmetric); nominal stiffness
of one actuator, symmetric: inboard aileron 0.170 %, outboard aileron 0.716 %, elevator
0.161 %; antisymmetric: 0.420 %, 0.777 %, 0.163 %, rudder 0.122 %; min MAC 0.9946. Without
fictitious masses the free-play frequencies from the nominal basis are off by more than
1000 %. Tolerances: 2.5-3 times these (below).
"""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import pytest

from aeroservo.ase.aircraft import SYMMETRIES, Aircraft
from aeroservo.io.model_file import read_model_file
from aeroservo.structure.comparison import fm_comparison
from aeroservo.structure.mass_properties import mass_properties

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "sailplane.toml"

#: FM check: elastic modes below this frequency (Hz)
F_MAX = 40.0
#: max relative frequency error, FM cleaned vs direct: free play (measured 0.12 %) and one
#: actuator at its nominal stiffness (measured 0.78 %)
TOL_FREE_PLAY = 0.004
TOL_NOMINAL = 0.02
#: min MAC of the cleaned modes with the direct ones (measured 0.9946)
MIN_MAC = 0.98

ACTUATORS = ("aileron_inboard", "aileron_outboard", "elevator", "rudder")
PAIRS = [(sym, name) for sym in SYMMETRIES for name in ACTUATORS
         if not (name == "rudder" and sym == "symmetric")]


@pytest.fixture(scope="module")
def aircraft() -> Aircraft:
    return read_model_file(EXAMPLE)


def test_the_example_reads_as_an_aircraft_with_four_actuators(aircraft):
    assert aircraft.name == "sailplane"
    assert tuple(a.name for a in aircraft.actuators) == ACTUATORS
    for a in aircraft.actuators:
        assert a.k_nominal > 100.0 and 0.0 < a.k_free_play < 0.1
        assert a.fictitious_inertia >= 40.0 and a.hinge_moment == a.surface
    assert [a.mirrored for a in aircraft.actuators] == [True, True, True, False]
    assert aircraft.actuator_symmetries(aircraft.actuator("rudder")) == ("antisymmetric",)
    assert [a.name for a in aircraft.actuators_in("symmetric")] == list(ACTUATORS[:3])
    assert aircraft.half_factor(aircraft.actuator("rudder")) == 0.5
    assert [(s.name, s.node, s.component, s.kind) for s in aircraft.sensors] == [
        ("roll_rate", 105, 4, "velocity"), ("pitch_rate", 105, 5, "velocity"),
        ("wing_tip_acceleration", 210, 3, "acceleration")]
    assert aircraft.trim_controls == ()
    assert aircraft.gaf.n_modes == 28 and aircraft.gaf.k_max == 2.5
    assert aircraft.rfa.minimum_state_lags == 12
    n_boxes = sum(p.n_boxes for p in aircraft.aero.panels)
    assert 250 <= n_boxes <= 400  # a modest mesh: quick GAFs


def test_physically_sensible(aircraft):
    mp = mass_properties(aircraft.full())
    assert 300.0 < mp.mass < 350.0  # kg, with the pilot
    mac = aircraft.aero.reference_chord
    x_le_mac = 0.1639  # m, leading edge of the mean aerodynamic chord (the two trapezoids)
    assert 0.20 < (mp.cg[0] - x_le_mac) / mac < 0.35 and abs(mp.cg[1]) < 1e-12
    for sym in SYMMETRIES:
        nominal = aircraft.direct_modes(sym, "nominal")
        f = nominal.frequencies
        assert np.sum(np.abs(f) < 1e-3) == 3  # rigid-body modes of a free half
        assert np.all(np.diff(f) >= 0) and f[-1] > 100.0
        # free play: one near-zero mode per actuator moving in the half (its surface free)
        free = aircraft.direct_modes(sym, "free_play").frequencies
        n_free = len(aircraft.actuators_in(sym))
        assert np.sum((np.abs(free) > 1e-3) & (free < 1.0)) == n_free
        assert np.all(free[3 + n_free:] > 2.0)
    sym = aircraft.direct_modes("symmetric", "nominal")
    assert 2.0 < sym.frequencies[3] < 3.0  # first wing bending
    # first wing torsion (wing twist at y = 4.5 m times the chord there against the tip's
    # heave): none below 10 Hz, the first one between 10 and 25 Hz
    twist = np.abs(sym.node_shapes(206)[4]) * 0.70
    heave = np.abs(sym.node_shapes(210)[2])
    torsion = [f for f, t, h in zip(sym.frequencies[3:], twist[3:], heave[3:], strict=True)
               if t > h]
    assert 10.0 < torsion[0] < 25.0
    anti = aircraft.direct_modes("antisymmetric", "nominal").frequencies
    assert 5.0 < anti[3] < 8.0  # fin bending (T-tail), then antisymmetric wing bending


@pytest.fixture(scope="module")
def comparisons(aircraft):
    """The Table-1 comparison for every actuator in every half it moves in: one FM basis per
    half with all its actuators' fictitious masses, that actuator at its nominal stiffness
    (the half model's share of it), the others in free play."""
    out = {}
    for sym, name in PAIRS:
        a = aircraft.actuator(name)
        out[(sym, name)] = fm_comparison(
            aircraft.half(sym, "free_play"), a.spring, aircraft.fictitious_masses(sym),
            aircraft.half_factor(a) * a.k_nominal, aircraft.gaf.n_modes)
    return out


@pytest.mark.parametrize(("symmetry", "actuator"), PAIRS, ids=[f"{s}-{a}" for s, a in PAIRS])
def test_fictitious_mass_check_every_actuator(aircraft, comparisons, symmetry, actuator):
    cmp = comparisons[(symmetry, actuator)]
    assert cmp.n_rigid == 3
    assert len(aircraft.fictitious_masses(symmetry)) == len(aircraft.actuators_in(symmetry))
    for case, tol in ((cmp.soft, TOL_FREE_PLAY), (cmp.nominal, TOL_NOMINAL)):
        below = case.direct.frequencies[cmp.n_rigid:] < F_MAX
        assert below.sum() >= 11
        err = case.frequency_errors(cmp.n_rigid)[below]
        assert err.max() < tol, (case.stiffness, err.max())
        assert case.mac_diagonal(cmp.n_rigid)[below].min() > MIN_MAC
    # the nominal stiffness really changes the modes (the surface's rotation mode) ...
    nominal, soft = cmp.nominal.direct.frequencies, cmp.soft.direct.frequencies
    assert np.max(np.abs(nominal - soft)[cmp.n_rigid:] / soft[cmp.n_rigid:]) > 0.2
    # ... and without fictitious masses the free play cannot be represented
    below = cmp.soft.direct.frequencies[cmp.n_rigid:] < F_MAX
    wo = cmp.soft.without_fm_errors(cmp.n_rigid)[below]
    assert wo.max() > 1.0


@pytest.mark.slow
def test_plants_build_with_every_actuator(aircraft):
    """Minimum-State plants (measured on a 2-core machine: 97-99 s cold, the doublet
    lattice then cached on disk; 29 s warm, the two fits, 65 s with the machine loaded): the
    asymmetric aircraft's
    inputs are the right and left hinge moments of the mirrored actuators and the rudder's;
    the connected aircraft has no spurious unstable root."""
    from aeroservo.ase.plants import aircraft_plants

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the highest modes' aerodynamics are extrapolated
        plants = aircraft_plants(aircraft, rfa="minimum_state")
        asym = plants.asymmetric(30.0, "connected")
        halves = {s: plants.half(s, 30.0, "connected") for s in SYMMETRIES}
    assert asym.inputs == ("M_aileron_inboard_right", "M_aileron_inboard_left",
                           "M_aileron_outboard_right", "M_aileron_outboard_left",
                           "M_elevator_right", "M_elevator_left", "M_rudder")
    for name in ("roll_rate", "pitch_rate", "wing_tip_acceleration",
                 "wing_tip_acceleration_left", "delta_a_rudder", "HM_rudder",
                 "delta_a_elevator_left"):
        assert name in asym.outputs
    assert halves["symmetric"].inputs == ("M_aileron_inboard", "M_aileron_outboard",
                                          "M_elevator")
    assert halves["antisymmetric"].inputs == ("M_aileron_inboard", "M_aileron_outboard",
                                              "M_elevator", "M_rudder")
    g = plants.gafs["antisymmetric"]
    assert g.rows[g.n_modes:] == tuple(f"hinge moment {s}" for s in ACTUATORS)
    for p in (*halves.values(), asym):
        assert np.linalg.eigvals(p.A).real.max() < 0.05, p.name
