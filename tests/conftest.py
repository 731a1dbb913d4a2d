"""Shared fixtures and helpers of the test suite."""

from __future__ import annotations

import functools
from pathlib import Path

import numpy as np
import pytest

from aeroservo.structure import Beam, BeamSection, Constraint, Node, StructuralModel
from aeroservo.validation.data import directory as validation_data_directory

ROOT = Path(__file__).resolve().parents[1]

# aeroservo's dense problems are small: multithreaded BLAS only adds contention (see
# aeroservo._blas); the whole test session runs single-threaded
from threadpoolctl import threadpool_limits  # noqa: E402

_BLAS_LIMIT = threadpool_limits(limits=1, user_api="blas")
#: the validation data packaged with aeroservo (aeroservo.validation.data), one folder per case
VALIDATION = validation_data_directory()


def straight_beam(
    n_el: int,
    length: float,
    section: BeamSection,
    *,
    direction=(0.0, 1.0, 0.0),
    orientation=(1.0, 0.0, 0.0),
    clamped: bool = True,
    origin=(0.0, 0.0, 0.0),
) -> StructuralModel:
    """A uniform beam of ``n_el`` elements along ``direction``, clamped at its first node."""
    d = np.asarray(direction, float)
    d = d / np.linalg.norm(d)
    o = np.asarray(origin, float)
    nodes = tuple(Node(i + 1, tuple(o + d * length * i / n_el)) for i in range(n_el + 1))
    beams = tuple(Beam(1000 + i, (i + 1, i + 2), section, orientation) for i in range(n_el))
    cons = (Constraint((1,), "123456"),) if clamped else ()
    return StructuralModel(nodes, beams, constraints=cons, name="beam")


@functools.cache
def _uav():
    from aeroservo.models import build_uav

    return build_uav()


@pytest.fixture(scope="session")
def uav():
    return _uav()


#: chordwise boxes of the coarser mesh the machinery tests use (the UAV's mesh before the
#: mesh-convergence study chose the built-in one): a third of the built-in counts, about a
#: ninth of the AIC work
COARSE_CHORD_BOXES = {"wing": 12, "horizontal tail": 7, "vertical tail": 8}


@functools.cache
def _uav_coarse():
    import dataclasses

    from aeroservo.models.uav import UAVParameters
    from aeroservo.models.uav_aero import uav_aero_model

    return dataclasses.replace(_uav(), aero=uav_aero_model(UAVParameters(),
                                                           COARSE_CHORD_BOXES))


@pytest.fixture(scope="session")
def uav_coarse():
    """The built-in UAV on the coarser :data:`COARSE_CHORD_BOXES` mesh (structure, splines and
    actuators as built in), for tests of machinery (caches, identities, plant assembly) that
    do not test the built-in aircraft's numbers."""
    return _uav_coarse()


@pytest.fixture(scope="session")
def aic_cache():
    """The AIC cache shared by the whole test session: ``$AEROSERVO_CACHE_DIR`` or
    ``~/.cache/aeroservo``, the one the CLI, the demo and ``validate`` use, so that each
    mesh's AICs at each list of reduced frequencies are computed once per session (and, on a
    machine that keeps the folder, once). Entries are keyed by every input of the AICs and
    the doublet-lattice implementation, so sharing them cannot change a result; tests of the
    cache itself use their own empty folders."""
    from aeroservo.aero.cache import default_cache

    return default_cache()


@functools.cache
def _uav_comparison(symmetry: str):
    from aeroservo.structure.comparison import fm_comparison

    u = _uav()
    a = u.actuator("aileron")
    return fm_comparison(
        u.half(symmetry, "free_play"), a.spring, list(u.fictitious_masses(symmetry)),
        u.half_factor(a) * a.k_nominal, 17
    )


@pytest.fixture(scope="session")
def uav_comparison():
    return _uav_comparison


#: a short k list for tests that need the UAV's GAFs but not the full RFA quality
TEST_K = (0.0, 0.1, 0.3, 0.6, 1.0, 2.0)


@pytest.fixture(scope="session")
def uav_test_gafs(aic_cache):
    """GAFs (17 modes, both half models) of the UAV on the coarser mesh (:func:`uav_coarse`)
    at TEST_K, computed once per session: for tests of fits, plants and caches, not of the
    built-in aircraft's numbers."""
    from aeroservo.ase.plants import aircraft_gafs

    return aircraft_gafs(_uav_coarse(), k=TEST_K, cache=aic_cache)


@pytest.fixture(scope="session")
def uav_test_rfas(uav_test_gafs):
    """Roger fits (2 lags) of the test GAFs, per half model: (basis, rfa, gaf)."""
    from aeroservo.rfa import Constraints, Roger

    out = {}
    for sym, g in uav_test_gafs.items():
        rfa = Roger(n_lags=2).fit(g.k, g.Q, g.reference_length,
                                  constraints=Constraints(steady=True))
        out[sym] = (_uav().plant_basis(sym), rfa, g)
    return out


# -- parallel runs (pytest-xdist: ``-n 2``, ``--dist loadgroup`` from the addopts) ---------------

@pytest.hookimpl(tryfirst=True)  # before xdist's own hook, which reads the groups
def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    """Each test module is one unit of work for pytest-xdist's ``loadgroup`` scheduler (the
    module's tests run in order in one worker, its module-scoped fixtures are computed once),
    unless a test names its own ``xdist_group``: tests that share a heavy result cached in
    the module (one validation case's rows) or that must not run beside each other. Without
    ``-n`` the marks have no effect."""
    for item in items:
        if item.get_closest_marker("xdist_group") is None:
            item.add_marker(pytest.mark.xdist_group(item.nodeid.split("::", 1)[0]))
