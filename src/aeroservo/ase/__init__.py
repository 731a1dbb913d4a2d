"""Aircraft descriptions and state-space aeroservoelastic plants: the generic
:class:`Aircraft` with its actuators and sensors, the plant of Eq. (6) with direct-force
(hinge-moment) inputs, the symmetric + antisymmetric assembly (Eq. 9) and the plants of an
aircraft for any number of actuators."""

from aeroservo.ase.aircraft import (
    Actuator,
    Aircraft,
    GafSettings,
    RfaSettings,
    Sensor,
    TrimControl,
)
from aeroservo.ase.asymmetric import ActuatorPort, asymmetric_plant
from aeroservo.ase.control_mode import control_mode_shape, modal_inertia_coupling
from aeroservo.ase.plant import NodeOutput, aeroelastic_plant, dynamic_pressure
from aeroservo.ase.plants import (
    AircraftPlants,
    aircraft_gafs,
    aircraft_plants,
    configurations,
    fit_rfa,
)
from aeroservo.ase.statespace import StateSpaceModel

__all__ = ["Actuator", "ActuatorPort", "Aircraft", "AircraftPlants", "GafSettings",
           "NodeOutput", "RfaSettings", "Sensor", "StateSpaceModel", "TrimControl",
           "aeroelastic_plant", "aircraft_gafs", "aircraft_plants", "asymmetric_plant",
           "configurations", "control_mode_shape", "dynamic_pressure", "fit_rfa",
           "modal_inertia_coupling"]
