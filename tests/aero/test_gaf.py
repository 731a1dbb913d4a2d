"""Generalized aerodynamic forces: half models against the full-span aircraft, steady lift,
caching and errors."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from aeroservo.aero.cache import AICCache
from aeroservo.aero.gaf import generalized_aero_forces
from aeroservo.aero.spline import BeamSpline
from aeroservo.errors import ModelError
from aeroservo.structure.modes import ModalBasis
from aeroservo.validation.symmetry_identity import half_vs_full_gaf_error


@pytest.mark.parametrize("symmetry", ["symmetric", "antisymmetric"])
def test_half_model_gafs_equal_full_span(uav_coarse, tmp_path, symmetry):
    """The full-span aircraft (explicit left panels, splines on mirrored nodes, modes expanded
    by reflection parity) has exactly twice the half model's GAFs (an identity of the
    machinery: on the coarser mesh; ``aeroservo validate aero`` checks the built-in one)."""
    err = half_vs_full_gaf_error(uav_coarse, symmetry, cache=AICCache(tmp_path))
    assert err < 1e-8, err


def test_steady_lift_slope_of_the_wing(uav, tmp_path):
    """Q(0) of a rigid pitch on the rigid heave row is the lift slope times the (half) area:
    through splines and modes, the UAV's wing alone gives the lift slope of a rectangular
    aspect-ratio-10 wing computed directly from the pressure AIC (within 1 %: the grids
    differ), which lies below Helmbold's elliptic-wing estimate, as rectangular wings do."""
    wing = dataclasses.replace(uav.aero, panels=uav.aero.panels[:2], controls=(), name="wing")
    wing_nodes = next(s.nodes for s in uav.splines if s.name == "wing")
    splines = (BeamSpline("wing", ("wing inboard", "wing outboard"), wing_nodes),)
    model = uav.half("symmetric")
    from aeroservo.structure import rigid_body_vectors

    r = rigid_body_vectors(model)[:, [2, 4]]  # heave (tz) and pitch (ry, nose up)
    basis = ModalBasis(np.zeros(2), r, np.eye(2), np.zeros((2, 2)),
                       tuple(n.id for n in model.nodes))
    g = generalized_aero_forces(wing, splines, model, basis, "symmetric", mach=0.0, k=(0.0,),
                                cache=AICCache(tmp_path))
    from aeroservo.models.uav import UAVParameters

    p = UAVParameters()
    cla = g.Q[0, 0, 1].real / (p.semispan * p.chord)
    ar = 2 * p.semispan / p.chord
    from aeroservo.validation.aero_dlm import lift_curve_slope

    assert cla == pytest.approx(lift_curve_slope(ar), rel=0.01)
    helmbold = 2 * np.pi * ar / (2 + np.sqrt(ar**2 + 4))
    assert 0.9 * helmbold < cla < helmbold
    # heave displacement alone produces no steady force
    assert abs(g.Q[0, 0, 0]) < 1e-10 * abs(g.Q[0, 0, 1])


def test_cache_hit_and_errors(uav_coarse, tmp_path):
    uav = uav_coarse  # the cache and the checks of the input: the coarser mesh is enough
    model = uav.half("antisymmetric")
    basis = uav.fm_basis("antisymmetric", 8).modal_model()
    cache = AICCache(tmp_path)
    kw = dict(mach=0.0, k=(0.0, 0.5), cache=cache)
    first = generalized_aero_forces(uav.aero, uav.splines, model, basis, "antisymmetric", **kw)
    second = generalized_aero_forces(uav.aero, uav.splines, model, basis, "antisymmetric",
                                     hinge_moment_rows=("aileron",), **kw)
    assert not first.info["cache_hit"] and second.info["cache_hit"]
    np.testing.assert_array_equal(first.Q, second.Q[:, :-1, :])
    assert second.rows[-1] == "hinge moment aileron"
    other = uav.fm_basis("antisymmetric", 8).modal_model()
    bad = dataclasses.replace(other, node_ids=other.node_ids[::-1])
    with pytest.raises(ModelError, match="does not belong to model"):
        generalized_aero_forces(uav.aero, uav.splines, model, bad, "antisymmetric", **kw)
    with pytest.raises(ModelError, match="unknown control surface 'flap'"):
        generalized_aero_forces(uav.aero, uav.splines, model, basis, "antisymmetric",
                                control_columns=("flap",), **kw)
    with pytest.raises(ModelError, match="symmetry 'full'"):
        generalized_aero_forces(uav.aero, uav.splines, model, basis, "full", **kw)
    with pytest.raises(ModelError, match="Mach"):
        generalized_aero_forces(uav.aero, uav.splines, model, basis, "antisymmetric",
                                mach=1.2, k=(0.0,), cache=None)
    with pytest.raises(ModelError):
        generalized_aero_forces(uav.aero, uav.splines, model, basis, "antisymmetric",
                                mach=0.0, k=(0.5, 0.5), cache=None)
