"""LCO maps: a case swept over a grid of its inputs (``aeroservo lco map CASE.toml``), each
case by one or more engines (time simulation, harmonic balance), on a local
process pool or a dask.distributed cluster, with every finished case stored under the hash of
its inputs (``--resume``), the map written into zarr as it runs and into netCDF at the end.

Modules, one concept each: :mod:`~.axes` (what may be swept, the values of a sweep),
:mod:`~.quantities` (the named scalars of a case), :mod:`~.simulation_engine` (the
time-simulation engine), :mod:`~.harmonic_engine` (the harmonic-balance engine: its starting
guesses, deduplication, stability and reported cycle), :mod:`~.conner_target` and
:mod:`~.aircraft_target` (the models a map sweeps), :mod:`~.spec` (the ``[map]`` table),
:mod:`~.grid` (cases, keys, chunks), :mod:`~.store` (the per-case records), :mod:`~.tasks` (the
work of a chunk), :mod:`~.pool` and :mod:`~.dask_cluster` (the executors), :mod:`~.dataset`
(zarr and netCDF), :mod:`~.run` (:func:`run_map`).

Every map records ``case_status`` first (:data:`~.quantities.CASE_STATUSES`: "ok", or
"error" for a case whose engine raised; its message is in ``errors.json``, :mod:`~.run`).

Schema of the ``[map]`` table (examples: ``examples/conner_map.toml``,
``examples/uav_freeplay_map.toml``, ``examples/conner_hb_map.toml`` with both engines)::

    [map]
    engine = "time-simulation"   # the engine, "time-simulation" (default) or
                                 # "harmonic-balance", or a list of both
    # -- keys of the time-simulation engine
    duration_s = 20.0            # simulated time, s (default: the case's / the model's)
    time_step_s = 0.0025         # output step, s (default: 1 / the case's output rate, or
                                 # the model's)
    window_s = [10.0, 20.0]      # analysis window, s (default: the second half)
    rtol = 1e-3                  # tolerance of the LCO classifier
    signals = ["beta", "alpha"]  # recorded signals (default: the case's outputs / the
                                 # model's h, alpha, beta)
    lco_signal = "beta"          # its status "lco" marks the map's LCO region (default: the
                                 # first signal)
    # -- keys of the harmonic-balance engine
    harmonics = 1                # K >= 1 (at most 32): harmonics 1..K; K > 1 the
                                 # multi-harmonic balance from the one-harmonic cycles
    aerodynamics = "tabulated"   # aircraft: "tabulated" (GAFs interpolated in k, default)
                                 # or "rfa" (the simulated rational approximation); Conner:
                                 # "theodorsen" (exact, default) or "rfa"
    # -- keys of both


    [map.axes]                   # one entry per axis, in the order of the dimensions
    speed_ratio = { start = 0.2, stop = 0.8, num = 25 }   # evenly spaced, both ends in
    gap_deg = { values = [0.5, 1.0, 2.12] }               # or the values themselves

Aircraft case files (every table of :mod:`aeroservo.studies.case_file`, one speed) sweep the
keys ``flight.speed`` (m/s), ``flight.density`` (kg/m^3), ``freeplay.right_deg``,
``freeplay.left_deg``, ``freeplay.preload_right_Nm``, ``freeplay.preload_left_Nm`` (N m:
the constant hinge moments on the free-play actuator's surfaces, in the sign of the plant's
``M_<a>_right`` / ``M_<a>_left`` inputs, part of the 1-g trim; any finite value),
``trim.aileron_command_deg`` (deg), ``controller.kp``, ``controller.ki`` (fixed gains
only), written as dotted keys of ``[map.axes]`` (``flight.speed = {...}``). The Conner
section (``[model] name = "conner1997"``, optionally ``parameters = FILE``) sweeps
``speed_mps`` or ``speed_ratio`` (U/U_F with U_F = ``[map] reference_speed_mps``, default the
model's own linear flutter speed), ``gap_deg``, ``preload_Nmpm`` (a constant hinge moment
on the flap, N m per metre of span like the section's every force, the sign of its
``M_flap`` input; default 0), ``disturbance`` (alpha(0) over the half-gap) and
``density_kgpm3``; ``[map.fixed]`` sets those that are not swept.

Engines and their keys: every key is read and checked whichever engines are selected, and a
key of an engine that is not selected has no effect (a map file may keep both engines' keys
and switch ``engine``). With several engines every quantity is prefixed by the engine's name
(``time_simulation_lco``, ``harmonic_balance_lco``); with one there is no prefix. The
harmonic-balance engine records ``lco`` (1: a stable cycle exists), ``harmonic_status``
(:data:`~.quantities.HARMONIC_STATUSES`), ``frequency``, per free play ``<e>_first_harmonic``,
``<e>_phase``, ``<e>_offset`` (``<e>`` the signal it reads: ``delta_flap``,
``delta_s_<actuator>_right``/``_left``), per signal ``<s>_cycle_amplitude``,
``<s>_cycle_mean``, and ``solutions``, ``stable_solutions``, ``residual``,
``newton_iterations``; an aircraft case needs a periodic scenario (``open-loop-step``,
``roll-step-freeplay``) for it.
"""

from aeroservo.studies.lco_map.axes import Axis, AxisRule
from aeroservo.studies.lco_map.dask_cluster import DaskCluster
from aeroservo.studies.lco_map.harmonic_engine import HarmonicBalanceEngine, HarmonicSetup
from aeroservo.studies.lco_map.pool import ProcessPool
from aeroservo.studies.lco_map.quantities import (
    HARMONIC_STATUSES,
    LCO_STATUSES,
    SIMULATION_STATUSES,
    Quantity,
)
from aeroservo.studies.lco_map.run import LCOMap, MapProgress, run_map
from aeroservo.studies.lco_map.simulation_engine import SimulationEngine, SimulationSetup
from aeroservo.studies.lco_map.spec import ENGINES, MapSpec, read_map

__all__ = ["ENGINES", "HARMONIC_STATUSES", "LCO_STATUSES", "SIMULATION_STATUSES", "Axis",
           "AxisRule", "DaskCluster", "HarmonicBalanceEngine", "HarmonicSetup", "LCOMap",
           "MapProgress", "MapSpec", "ProcessPool", "Quantity", "SimulationEngine",
           "SimulationSetup", "read_map", "run_map"]
