"""Model files of the CLI tests: the built-in UAV written as a model file, a light variant (few
modes and lags: fast fits) and a variant with a second actuator (a rudder in the plane of
symmetry). Their panels are the UAV's, so the GAFs reuse the UAV's cached AICs.

A helper module, not a conftest.py: a second conftest module would take the name
``conftest`` that the suite's modules import helpers from (``from conftest import ...``).
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import pytest

#: the light variants' settings: modes per half model and rational-approximation lags
LIGHT_MODES = 10


def uav_with_rudder():
    """The UAV with a rudder on the fin: a hinge-line beam at 75 % of the fin chord, hinged to
    the fin nodes about z, and its actuator spring (free play 0.001, nominal 30 N m/rad) in
    the plane of symmetry (an antisymmetric surface)."""
    from aeroservo.aero.geometry import ControlSurface
    from aeroservo.ase.aircraft import Actuator
    from aeroservo.models import build_uav
    from aeroservo.structure.model import Beam, BeamSection, Dof, Node, RigidLink, ScalarSpring

    uav = build_uav()
    s = uav.structure
    fin = [n for n in s.nodes if 501 <= n.id < 600]
    x_hinge = fin[0].xyz[0] + 0.2
    first = max(n.id for n in s.nodes) + 1
    nodes = tuple(Node(first + i, (x_hinge, 0.0, f.xyz[2])) for i, f in enumerate(fin))
    links = tuple(RigidLink(4901 + i, f.id, (first + i,), (1, 2, 3, 4, 5), name=f"rudder {i}")
                  for i, f in enumerate(fin))
    section = BeamSection(1.0e6, 50.0, 50.0, 3000.0, 0.5, 0.002)
    beams = tuple(Beam(1901 + i, (first + i, first + i + 1), section, (1.0, 0.0, 0.0))
                  for i in range(len(fin) - 1))
    spring = ScalarSpring(3901, Dof(first, 6), 30.0, Dof(fin[0].id, 6), name="rudder_actuator")
    structure = dataclasses.replace(s, nodes=s.nodes + nodes, beams=s.beams + beams,
                                    springs=(*s.springs, spring),
                                    rigid_links=s.rigid_links + links)
    aero = dataclasses.replace(uav.aero, controls=(
        *uav.aero.controls, ControlSurface("rudder", "vertical tail", chord_start=0.75)))
    rudder = Actuator("rudder", "rudder_actuator", "rudder", k_nominal=30.0, k_free_play=0.001,
                      fictitious_inertia=100.0, mirrored=False)
    return uav.replace(name="uav_rudder", structure=structure, aero=aero,
                       actuators=(*uav.actuators, rudder),
                       description="the UAV with a rudder actuator (CLI tests)")


def _light(aircraft):
    from aeroservo.ase.aircraft import RfaSettings

    return aircraft.replace(gaf=dataclasses.replace(aircraft.gaf, n_modes=LIGHT_MODES),
                            rfa=RfaSettings(flutter_lags=2, roger_lags=1, minimum_state_lags=2))


_FILES: dict[str, Path] = {}


def model_files(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    """Model files written by :func:`aeroservo.io.model_file.write_model_file`, once per
    session: ``"uav"`` (the built-in UAV), ``"light"`` (the UAV with 10 modes and 1-2 lags),
    ``"rudder"`` (the UAV with a rudder actuator) and ``"rudder_light"``."""
    from aeroservo.io.model_file import write_model_file
    from aeroservo.models import build_uav

    if not _FILES:
        d = tmp_path_factory.mktemp("models")
        uav, rudder = build_uav(), uav_with_rudder()
        for key, ac in (("uav", uav), ("light", _light(uav)), ("rudder", rudder),
                        ("rudder_light", _light(rudder))):
            write_model_file(ac, d / f"{key}.toml")
            _FILES[key] = d / f"{key}.toml"
    return _FILES
