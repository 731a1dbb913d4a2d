"""Arrays and numbers passed to the Python API, drawn from hostile strategies, keep the promise
of :mod:`promise`: a :class:`ModelError` naming the argument, or a result whose arrays are
real and finite; never another exception, a numpy ComplexWarning or a truncated value."""

from __future__ import annotations

import functools
import warnings

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st
from promise import hostile_arrays, hostile_floats

from aeroservo.ase import aeroelastic_plant
from aeroservo.ase.statespace import StateSpaceModel
from aeroservo.errors import ModelError
from aeroservo.nonlinear import FreePlay, simulate
from aeroservo.rfa import Roger

API = settings(max_examples=60, deadline=None, derandomize=True)


def _calls(fn, *args, **kw):
    """``fn(*args, **kw)`` with numpy warnings as errors: a ModelError or the result."""
    with warnings.catch_warnings():
        warnings.simplefilter("error", np.exceptions.ComplexWarning)
        warnings.simplefilter("error", RuntimeWarning)
        try:
            return fn(*args, **kw)
        except ModelError as exc:
            assert "\n" not in str(exc) and str(exc)
            return exc


def _two_states() -> StateSpaceModel:
    return StateSpaceModel([[0.0, 1.0], [-4.0, -0.4]], [[0.0], [1.0]], [[1.0, 0.0]], [[0.0]],
                           ["x", "v"], ["u"], ["y"], name="oscillator")


@API
@given(a=hostile_arrays(), b=hostile_arrays(), c=hostile_arrays(), d=hostile_arrays())
def test_state_space_model_arrays(a, b, c, d):
    shapes = [np.shape(x) if isinstance(x, np.ndarray) else None for x in (a, b, c, d)]
    n = shapes[0][0] if shapes[0] and len(shapes[0]) == 2 else 1
    m = shapes[1][1] if shapes[1] and len(shapes[1]) == 2 else 0
    p = shapes[2][0] if shapes[2] and len(shapes[2]) == 2 else 0
    out = _calls(StateSpaceModel, a, b, c, d, [f"x{i}" for i in range(n)],
                 [f"u{i}" for i in range(m)], [f"y{i}" for i in range(p)])
    if isinstance(out, StateSpaceModel):
        for mat in (out.A, out.B, out.C, out.D):
            assert mat.dtype == np.float64 and np.all(np.isfinite(mat))
        assert out.A.shape == (n, n) and out.B.shape[0] == n and out.C.shape[1] == n
    else:
        assert isinstance(out, ModelError)


@API
@given(t=hostile_arrays(), x0=hostile_arrays())
def test_simulate_times_and_initial_state(t, x0):
    out = _calls(simulate, _two_states(), t, x0)
    if not isinstance(out, ModelError):
        assert np.all(np.isfinite(out.y)) and out.y.dtype == np.float64


@API
@given(u=st.one_of(hostile_arrays(), hostile_floats(), st.complex_numbers(),
                   st.tuples(hostile_arrays(), hostile_arrays())))
def test_simulate_input_signals(u):
    out = _calls(simulate, _two_states(), np.linspace(0.0, 1.0, 11), None, inputs={"u": u})
    if not isinstance(out, ModelError):
        assert np.all(np.isfinite(out.y))


@API
@given(gap=hostile_floats(), stiffness=hostile_floats(), max_events=st.one_of(
    st.integers(-5, 5), hostile_floats()))
def test_simulate_free_play_arguments(gap, stiffness, max_events):
    def run():
        fp = FreePlay("y", "u", stiffness, gap)
        return simulate(_two_states(), np.linspace(0.0, 1.0, 11), [0.1, 0.0], elements=[fp],
                        max_events=max_events)

    out = _calls(run)
    if not isinstance(out, ModelError):
        assert out.status in ("ok", "max_events", "diverged") and out.message


@functools.cache
def _section():
    from aeroservo.models.conner import build_conner

    return build_conner()


@API
@given(velocity=st.one_of(hostile_floats(), st.complex_numbers()),
       density=st.one_of(hostile_floats(), st.complex_numbers()),
       damping=st.one_of(hostile_arrays(), hostile_floats()))
# found by hypothesis 6.177 in a fresh install: k = omega L / V overflowed to a warning
@example(velocity=5e-324, density=1e308, damping=0.0)
def test_plant_builder_arguments(velocity, density, damping):
    s = _section()
    out = _calls(aeroelastic_plant, s.basis, s.rfa, velocity=velocity, density=density,
                 damping=damping, k_max=s.k_max)
    if isinstance(out, StateSpaceModel):
        assert np.all(np.isfinite(out.A))


@API
@given(bhh=hostile_arrays())
def test_plant_builder_damping_matrix(bhh):
    s = _section()
    out = _calls(aeroelastic_plant, s.basis, s.rfa, velocity=20.0, density=1.225, Bhh=bhh,
                 k_max=s.k_max)
    if isinstance(out, StateSpaceModel):
        assert np.all(np.isfinite(out.A))


def _gaf(k: np.ndarray) -> np.ndarray:
    """A smooth 2 x 2 test GAF with one lag (exactly fitted by Roger's form)."""
    ik = 1j * np.asarray(k)
    a0 = np.array([[1.0, 0.2], [0.1, 0.5]])
    a1 = np.array([[0.3, 0.0], [0.1, 0.2]])
    return a0 + ik[:, None, None] * a1 + (ik / (ik + 0.3))[:, None, None] * a0


@API
@given(k=hostile_arrays(), length=st.one_of(hostile_floats(), st.complex_numbers()),
       weights=st.one_of(st.none(), hostile_arrays()))
def test_rfa_fit_arguments(k, length, weights):
    kk = np.linspace(0.0, 1.0, 6)
    q = _gaf(kk)
    out = _calls(Roger(n_lags=1).fit, kk if isinstance(k, str) else k, q, length,
                 weights=weights)
    if not isinstance(out, ModelError):
        assert np.all(np.isfinite(out.A0))


@pytest.mark.parametrize("k", [np.linspace(0, 1, 6) * (1 + 0.5j), [0.0, 0.2j, 0.5, 1.0]])
def test_rfa_fit_refuses_complex_reduced_frequencies(k):
    with pytest.raises(ModelError, match=r"k \(reduced frequencies\): expected real numbers"):
        Roger(n_lags=1).fit(k, _gaf(np.abs(np.asarray(k))), 1.0)
