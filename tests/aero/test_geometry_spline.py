"""Panel geometry, control surfaces and splines (no aerodynamics)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from aeroservo.aero.geometry import AeroModel, ControlSurface, MacroPanel
from aeroservo.aero.spline import BeamSpline, SurfaceSpline, spline_matrices
from aeroservo.errors import ModelError
from aeroservo.structure import rigid_body_vectors
from aeroservo.structure.model import Node, StructuralModel


def test_box_layout_normals_areas():
    p = MacroPanel("w", (0.1, 0.0, 0.0), 1.0, (0.3, 2.0, 0.2), 0.5, span_divisions=4,
                   chord_divisions=(0.0, 0.5, 0.75, 1.0))
    aero = AeroModel((p,))
    g = aero.grid()
    assert g.n == 12
    # exact trapezoid area: mean chord 0.75 times the span projected normal to x (2.0099)
    span = np.hypot(2.0, 0.2)
    assert g.areas.sum() == pytest.approx(0.75 * span, rel=1e-12)
    n = g.normals
    np.testing.assert_allclose(n, np.tile([0.0, -0.2, 2.0] / np.hypot(0.2, 2.0), (12, 1)),
                               atol=1e-12)
    # collocation points at 3/4 of each box chord
    first = g.corners[0]
    np.testing.assert_allclose(g.collocation_points[0],
                               0.5 * (first[0] + first[3]) + 0.75 * (0.5 * ((first[1] - first[0])
                                                                    + (first[2] - first[3]))))


def test_mirror_keeps_left_to_right_order_and_normal():
    aero = AeroModel((MacroPanel("w", (0, 0, 0), 1.0, (0, 2, 0.3), 1.0, 3, 2),
                      MacroPanel("fin", (0, 0, 0), 1.0, (0.2, 0, 1.0), 0.8, 2, 2)))
    g = aero.grid()
    assert list(g.side) == [1] * 6 + [0] * 4
    left = g.mirrored()
    assert left.n == 6
    assert np.all(left.corners[:, 3, 1] > left.corners[:, 0, 1])  # point 4 right of point 1
    np.testing.assert_allclose(left.normals, g.normals[:6] * [1, -1, 1], atol=1e-14)
    full = g.full_span()
    assert full.n == 16 and list(full.side[-6:]) == [-1] * 6


def test_control_surfaces_and_hinges():
    p = MacroPanel("wing", (0, 0, 0), 0.6, (0, 3, 0), 0.6, span_divisions=6, chord_divisions=8)
    aero = AeroModel((p,), (ControlSurface("ail", "wing", 0.75, span_range=(2 / 3, 1.0)),))
    g = aero.grid()
    idx = g.controls["ail"]
    assert idx.size == 2 * 2
    h0, axis = g.hinges["ail"]
    np.testing.assert_allclose(h0, [0.45, 2.0, 0.0])
    np.testing.assert_allclose(axis, [0, 1, 0])


@pytest.mark.parametrize(
    "build,match",
    [
        (lambda: MacroPanel("a", (0, 0, 0), 0.0, (0, 1, 0), 1.0), "root_chord must be positive"),
        (lambda: MacroPanel("a", (0, 0, 0), 1.0, (0.5, 0, 0), 1.0), "zero span"),
        (lambda: MacroPanel("a", (0, 1, 0), 1.0, (0, 0, 0), 1.0), "ordered right to left"),
        (lambda: MacroPanel("a", (0, 0, 0), 1.0, (0, 1, 0), 1.0, span_divisions=(0, 0.6, 0.5, 1)),
         "increase strictly"),
        (lambda: AeroModel((MacroPanel("a", (0, -1, 0), 1.0, (0, 1, 0), 1.0),)), "y < 0"),
        (lambda: AeroModel((MacroPanel("a", (0, 0, 0), 1, (0, 1, 0), 1, 2, 4),),
                           (ControlSurface("f", "a", 0.5), ControlSurface("g", "a", 0.7))),
         "control surfaces 'f' and 'g' overlap"),
        (lambda: AeroModel((MacroPanel("a", (0, 0, 0), 1, (0, 1, 0), 1, 2, 4),),
                           (ControlSurface("f", "b", 0.5),)), "unknown panel 'b'"),
        (lambda: AeroModel((MacroPanel("a", (0, 0, 0), 1, (0, 1, 0), 1, 2, 2),),
                           (ControlSurface("f", "a", 0.8),)), "contains no box"),
    ],
)
def test_bad_geometry_is_named(build, match):
    with pytest.raises(ModelError, match=match):
        build()


def _beam_and_wing(dihedral: float = 0.1):
    nodes = tuple(Node(i + 1, (0.25, 0.5 * i, dihedral * 0.5 * i)) for i in range(7))
    model = StructuralModel(nodes)
    panel = MacroPanel("w", (0.0, 0.0, 0.0), 1.0, (0.2, 3.0, 3.0 * dihedral), 0.6, 6, 4)
    aero = AeroModel((panel,))
    spline = BeamSpline("s", ("w",), tuple(n.id for n in nodes))
    return model, aero, spline


@pytest.mark.parametrize("dihedral", [0.0, 0.1])
def test_beam_spline_reproduces_rigid_body_motion_exactly(dihedral):
    model, aero, spline = _beam_and_wing(dihedral)
    g = aero.grid()
    motion = spline_matrices(aero, (spline,), model)
    r = rigid_body_vectors(model, reference=np.array([0.3, -0.2, 0.1]))
    n = g.normals
    for j in range(6):
        u0, th = np.zeros(3), np.zeros(3)
        (u0 if j < 3 else th)[j % 3] = 1.0
        for pts, mat in ((g.collocation_points, motion.h_colloc), (g.load_points, motion.h_load)):
            expected = np.einsum("ij,ij->i", n, u0 + np.cross(th, pts - [0.3, -0.2, 0.1]))
            np.testing.assert_allclose(mat @ r[:, j], expected, atol=1e-13)
        slope = n @ np.cross(th, [1.0, 0.0, 0.0])
        np.testing.assert_allclose(motion.slope @ r[:, j], slope, atol=1e-13)


@settings(max_examples=20, deadline=None)
@given(st.lists(st.floats(-10, 10), min_size=3 * 24, max_size=3 * 24))
def test_beam_spline_force_transfer_conserves_force_and_moment(values):
    """Box forces moved to the nodes by the transposed spline keep their resultant and
    moment (the spline reproduces rigid motion exactly)."""
    model, aero, spline = _beam_and_wing()
    g = aero.grid()
    pts = g.load_points
    f = np.array(values).reshape(-1, 3)
    gmat = spline.point_motion(model, pts)
    fg = gmat.T @ f.ravel()
    nodal = fg.reshape(-1, 6)
    xyz = model.coordinates
    total_f = nodal[:, :3].sum(axis=0)
    total_m = (np.cross(xyz, nodal[:, :3]) + nodal[:, 3:]).sum(axis=0)
    np.testing.assert_allclose(total_f, f.sum(axis=0), atol=1e-10)
    np.testing.assert_allclose(total_m, np.cross(pts, f).sum(axis=0), atol=1e-10)


def test_beam_spline_bending_follows_hermite_shape():
    """A cubic transverse field given by nodal displacements and slopes is interpolated
    exactly (Hermite), and the twist linearly."""
    model, aero, spline = _beam_and_wing(0.0)
    xyz = model.coordinates
    u = np.zeros(model.n_dof)
    y = xyz[:, 1]
    u[2::6] = 0.01 * y**3  # tz
    u[3::6] = 0.03 * y**2  # rx = d(tz)/dy
    pts = aero.grid().collocation_points
    got = spline.point_motion(model, pts) @ u
    # plus the rigid-chord rotation rx: tz(p) = w(y) + rx * (y-offset = 0), so exact w(y)
    np.testing.assert_allclose(got[2::3], 0.01 * pts[:, 1] ** 3, rtol=1e-12, atol=1e-15)


def test_spline_out_of_reach_and_coverage_errors():
    model, aero, _ = _beam_and_wing()
    short = BeamSpline("short", ("w",), (1, 2, 3))
    with pytest.raises(ModelError, match=r"beyond the ends of the node line 1\.\.3"):
        spline_matrices(aero, (short,), model)
    far = BeamSpline("far", ("w",), tuple(range(1, 8)), max_distance=0.1)
    with pytest.raises(ModelError, match="beyond max_distance"):
        spline_matrices(aero, (far,), model)
    with pytest.raises(ModelError, match="unknown panel 'x'"):
        spline_matrices(aero, (BeamSpline("s", ("x",), (1, 2)),), model)


def test_surface_spline_plane_and_rigid_motion():
    """Infinite-plate spline: exact for any plane field (rigid motions of a flat surface),
    and interpolating at the nodes."""
    rng = np.random.default_rng(1)
    pts = rng.uniform([0, 0], [1.0, 2.0], size=(12, 2))
    nodes = tuple(Node(i + 1, (x, y, 0.0)) for i, (x, y) in enumerate(pts))
    model = StructuralModel(nodes)
    aero = AeroModel((MacroPanel("w", (0, 0.1, 0), 0.9, (0, 1.9, 0), 0.9, 5, 3),))
    spl = SurfaceSpline("ips", ("w",), tuple(n.id for n in nodes))
    motion = spline_matrices(aero, (spl,), model)
    g = aero.grid()
    r = rigid_body_vectors(model)
    for j in (2, 3, 4):  # tz, rx, ry: out-of-plane rigid motions
        th = np.zeros(3)
        u0 = np.zeros(3)
        (u0 if j < 3 else th)[j % 3] = 1.0
        expected = u0[2] + np.cross(th, g.collocation_points)[:, 2]
        np.testing.assert_allclose(motion.h_colloc @ r[:, j], expected, atol=1e-10)
        np.testing.assert_allclose(motion.slope @ r[:, j],
                                   np.full(g.n, np.cross(th, [1, 0, 0])[2]), atol=1e-10)
    # a bumpy field is interpolated exactly at the structural nodes
    u = np.zeros(model.n_dof)
    u[2::6] = rng.standard_normal(len(nodes))
    at_nodes = model.coordinates
    h, _ = spl.rows(model, np.array([0.0, 0.0, 1.0]), at_nodes, at_nodes)
    np.testing.assert_allclose(h @ u, u[2::6], atol=1e-9)


def test_uav_mesh_meets_the_doublet_lattice_box_rule(uav):
    """Every UAV box chord is at most 0.08 V / f_max at 40 m/s and 60 Hz (the top of the GAFs'
    k range), the aileron hinge is a box edge, and the box aspect ratio is at most 8: the
    mesh-convergence study that chose the chordwise counts kept the 0.1 m spanwise strips
    (aspect ratio 6, 8 at the fin tip), since halving them moved the slow free-aileron root's
    crossing speed by 0.6 % on the 24 / 14 / 16 mesh (aspect ratios 4 and 2)."""
    from aeroservo.models.uav import UAVParameters
    from aeroservo.models.uav_aero import uav_aero_model

    params = UAVParameters()  # what build_uav() builds the session's UAV from
    dx_max = 0.08 * 40.0 / 60.0
    for panel in uav.aero.panels:
        corners = panel.box_corners()
        chords = corners[:, 1, 0] - corners[:, 0, 0]
        spans = np.hypot(*(corners[:, 3, 1:] - corners[:, 0, 1:]).T)
        assert chords.max() <= dx_max, panel.name
        assert (spans / chords).max() <= 8.0 + 1e-9, panel.name
    hinge = 1.0 - params.aileron_chord_fraction
    aileron = next(c for c in uav.aero.controls if c.name == uav.actuator("aileron").surface)
    assert aileron.chord_start == hinge
    outboard = next(p for p in uav.aero.panels if p.name == "wing outboard")
    assert min(abs(f - hinge) for f in outboard.chord_divisions) < 1e-12
    with pytest.raises(ModelError, match="inside a box"):
        uav_aero_model(params, {"wing": 10})
    with pytest.raises(ModelError, match="unknown surface"):
        uav_aero_model(params, {"canard": 4})
