"""State-space aeroservoelastic plants (Eq. 6), symmetric + antisymmetric assembly (Eq. 9)."""

from aeroservo.ase.asymmetric import ActuatorPort, asymmetric_plant
from aeroservo.ase.control_mode import control_mode_shape, modal_inertia_coupling
from aeroservo.ase.plant import NodeOutput, aeroelastic_plant, dynamic_pressure
from aeroservo.ase.statespace import StateSpaceModel

__all__ = ["ActuatorPort", "NodeOutput", "StateSpaceModel", "aeroelastic_plant", "asymmetric_plant",
           "control_mode_shape", "dynamic_pressure", "modal_inertia_coupling"]
