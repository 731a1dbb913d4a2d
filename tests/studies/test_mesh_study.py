"""Mesh-convergence study (aeroservo.studies.mesh): refined meshes, Richardson extrapolation
with a fitted order, and the UAV's slow antisymmetric free-aileron root on its own mesh."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from aeroservo.errors import ModelError
from aeroservo.studies.mesh import (
    extrapolate,
    gaf_difference,
    refined_aero,
    track_pk_root,
    track_state_space_root,
)


def _counts(aero):
    return {p.name: (len(p.chord_divisions) - 1, len(p.span_divisions) - 1)
            for p in aero.panels}


def test_refined_aero_keeps_the_hinge_on_a_box_edge(uav_coarse):
    uav = uav_coarse  # the refinement's rules, on the coarser mesh's counts
    base = _counts(uav.aero)
    assert base == {"wing inboard": (12, 20), "wing outboard": (12, 10),
                    "horizontal tail": (7, 8), "vertical tail": (8, 6)}
    assert _counts(refined_aero(uav.aero, 1.0)) == base
    assert _counts(refined_aero(uav.aero, 2.0)) == {
        "wing inboard": (24, 40), "wing outboard": (24, 20), "horizontal tail": (14, 16),
        "vertical tail": (16, 12)}
    # 1.25 x 12 = 15 wing boxes would put the aileron hinge (75 % chord) inside a box: the
    # nearest count with the hinge on an edge is 16; the other panels have no such edge
    r = _counts(refined_aero(uav.aero, 1.25))
    assert r["wing outboard"][0] == 16 and r["wing inboard"][0] == 15
    assert r["horizontal tail"] == (9, 10)  # round(8.75) = 9, 8 x 1.25 = 10
    for s in (2 / 3, 4 / 3, 5 / 3, 1.1, 0.5):
        n = _counts(refined_aero(uav.aero, s))["wing outboard"][0]
        assert n % 4 == 0
    # the directions apart: chordwise only, spanwise only
    assert _counts(refined_aero(uav.aero, 3.0, 1.0))["wing outboard"] == (36, 10)
    assert _counts(refined_aero(uav.aero, 1.0, 2.0))["vertical tail"] == (8, 12)
    with pytest.raises(ModelError, match="scale"):
        refined_aero(uav.aero, 0.0)
    with pytest.raises(ModelError, match="span_scale"):
        refined_aero(uav.aero, 1.0, -1.0)


def test_built_in_mesh_is_the_studys_threefold_chordwise_refinement(uav, uav_coarse):
    """The built-in mesh is the study's 36 / 21 / 24 row: the coarser mesh's chordwise counts
    times 3, its spanwise ones kept."""
    assert _counts(refined_aero(uav_coarse.aero, 3.0, 1.0)) == _counts(uav.aero) == {
        "wing inboard": (36, 20), "wing outboard": (36, 10), "horizontal tail": (21, 8),
        "vertical tail": (24, 6)}


def test_refined_aero_needs_equal_divisions(uav_coarse):
    uav = uav_coarse
    import dataclasses

    p = dataclasses.replace(uav.aero.panels[2], chord_divisions=(0.0, 0.1, 0.5, 1.0))
    aero = dataclasses.replace(uav.aero, panels=(*uav.aero.panels[:2], p, uav.aero.panels[3]))
    with pytest.raises(ModelError, match=r"horizontal tail.*equal divisions"):
        refined_aero(aero, 2.0)


@settings(max_examples=40, deadline=None)
@given(f0=st.floats(-10, 10), c=st.floats(0.1, 10) | st.floats(-10, -0.1),
       p=st.floats(0.3, 3.0))
def test_extrapolate_recovers_value_and_order(f0, c, p):
    h = np.array([0.075, 0.05, 0.0375, 0.03, 0.025])
    f = f0 + c * h ** p
    for n in (3, 5):
        e = extrapolate(h, f, n_finest=n)
        assert e.value == pytest.approx(f0, abs=1e-6 * (1 + abs(c)))
        assert e.order == pytest.approx(p, rel=1e-4)
        assert e.n_meshes == n and e.residual < 1e-8 * (1 + abs(c))
        assert e.at(0.05) == pytest.approx(f0 + c * 0.05 ** p, abs=1e-6 * (1 + abs(c)))


def test_extrapolate_uses_the_finest_meshes_and_checks_input():
    h = [0.1, 0.05, 0.025, 0.0125]
    f = [5.0, 2.0 + 0.05, 2.0 + 0.025, 2.0 + 0.0125]  # the coarsest mesh off the curve
    e = extrapolate(h, f, n_finest=3)
    assert e.value == pytest.approx(2.0, abs=1e-9) and e.order == pytest.approx(1.0, rel=1e-6)
    every = extrapolate(h, f)  # all four: the fit cannot pass the outlier
    assert every.residual > 0.01 and abs(every.value - 2.0) > 0.01
    with pytest.raises(ModelError, match="n_finest"):
        extrapolate(h, f, n_finest=2)
    with pytest.raises(ModelError, match="distinct"):
        extrapolate([0.1, 0.1, 0.05], [1.0, 2.0, 3.0])
    with pytest.raises(ModelError, match="finite"):
        extrapolate([0.1, 0.05, 0.02], [1.0, math.nan, 3.0])


def test_gaf_difference():
    q = np.ones((2, 3, 3), complex)
    d = gaf_difference(1.1 * q, q)
    np.testing.assert_allclose(d, [0.1, 0.1], rtol=1e-12)
    with pytest.raises(ModelError, match="shapes"):
        gaf_difference(q, q[:, :2])


@pytest.fixture(scope="module")
def uav_plants(uav):
    from aeroservo.ase.plants import aircraft_plants

    return aircraft_plants(uav)


def test_slow_free_aileron_root_on_the_built_in_mesh(uav_plants):
    # the slow antisymmetric free-aileron root, actuator disconnected (k about 0.22): on the
    # state-space plant (flutter RFA) and by p-k on the tabulated GAFs from the same root.
    # Regression pins of aeroservo's own output on the built-in 36 / 21 / 24 mesh (measured:
    # state space +0.1397 1/s at 8 m/s, unstable from the first speed, 5 m/s, to 35.34 m/s;
    # p-k +0.1295 1/s at 8 m/s, unstable from 5 m/s to 35.70 m/s)
    speeds = np.arange(5.0, 41.0, 1.0)
    ss = track_state_space_root(uav_plants, "antisymmetric", "disconnected", speeds, 0.22)
    pk = track_pk_root(uav_plants, "antisymmetric", "disconnected", ss)
    assert np.all((ss.reduced_frequency > 0.20) & (ss.reduced_frequency < 0.27))
    # the p-k root is the state-space one: same frequency within 1 % at every speed
    np.testing.assert_allclose(pk.frequency_hz, ss.frequency_hz, rtol=0.01)
    assert ss.growth_at(8.0) == pytest.approx(0.1397, rel=0.01)
    assert ss.unstable_at_first_speed and [d for _, d in ss.crossings] == [-1]
    assert ss.stabilizes_at == pytest.approx(35.34, abs=0.05)
    assert pk.growth_at(8.0) == pytest.approx(0.1295, rel=0.01)
    assert pk.unstable_at_first_speed and pk.stabilizes_at == pytest.approx(35.70, abs=0.05)
    # a crossing is a zero of the growth rate (bisected on the plant family)
    v = ss.stabilizes_at
    ev = np.linalg.eigvals(uav_plants.half("antisymmetric", v, "disconnected").A)
    near = ev[np.argmin(np.abs(ev - ss.roots[int(np.argmin(np.abs(ss.speeds - v)))]))]
    assert abs(near.real) < 1e-5
    with pytest.raises(ModelError, match="outside the tracked range"):
        ss.growth_at(45.0)
    with pytest.raises(ModelError, match="actuator configuration"):
        track_state_space_root(uav_plants, "antisymmetric", "free", speeds, 0.22)
