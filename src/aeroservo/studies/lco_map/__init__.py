"""LCO maps: a case swept over a grid of its inputs (``aeroservo lco map CASE.toml``), each
case by an engine (time simulation now; harmonic balance plugs in beside it), on a local
process pool or a dask.distributed cluster, with every finished case stored under the hash of
its inputs (``--resume``), the map written into zarr as it runs and into netCDF at the end.

Modules, one concept each: :mod:`~.axes` (what may be swept, the values of a sweep),
:mod:`~.quantities` (the named scalars of a case), :mod:`~.simulation_engine` (the
time-simulation engine), :mod:`~.conner_target` and :mod:`~.aircraft_target` (the models a map
sweeps), :mod:`~.spec` (the ``[map]`` table), :mod:`~.grid` (cases, keys, chunks),
:mod:`~.store` (the per-case records), :mod:`~.tasks` (the work of a chunk), :mod:`~.pool` and
:mod:`~.dask_cluster` (the executors), :mod:`~.dataset` (zarr and netCDF), :mod:`~.run`
(:func:`run_map`).

Schema of the ``[map]`` table (examples: ``examples/conner_map.toml``,
``examples/uav_freeplay_map.toml``)::

    [map]
    engine = "time-simulation"   # the engine (or a list of engines); the only one so far
    duration_s = 20.0            # simulated time, s (default: the case's / the model's)
    time_step_s = 0.0025         # output step, s (default: 1 / the case's output rate, or
                                 # the model's)
    window_s = [10.0, 20.0]      # analysis window, s (default: the second half)
    rtol = 1e-3                  # tolerance of the LCO classifier
    signals = ["beta", "alpha"]  # recorded signals (default: the case's outputs / the
                                 # model's h, alpha, beta)
    lco_signal = "beta"          # its status "lco" marks the map's LCO region (default: the
                                 # first signal)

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
"""

from aeroservo.studies.lco_map.axes import Axis, AxisRule
from aeroservo.studies.lco_map.dask_cluster import DaskCluster
from aeroservo.studies.lco_map.pool import ProcessPool
from aeroservo.studies.lco_map.quantities import LCO_STATUSES, SIMULATION_STATUSES, Quantity
from aeroservo.studies.lco_map.run import LCOMap, MapProgress, run_map
from aeroservo.studies.lco_map.simulation_engine import SimulationEngine, SimulationSetup
from aeroservo.studies.lco_map.spec import ENGINES, MapSpec, read_map

__all__ = ["ENGINES", "LCO_STATUSES", "SIMULATION_STATUSES", "Axis", "AxisRule", "DaskCluster",
           "LCOMap", "MapProgress", "MapSpec", "ProcessPool", "Quantity", "SimulationEngine",
           "SimulationSetup", "read_map", "run_map"]
