"""Built-in example vehicles: the reference paper's UAV, the Goland wing, Conner et al.'s
typical section and the Hodges-Pierce typical section."""

from aeroservo.models.uav import UAVParameters, build_uav

__all__ = ["UAVParameters", "build_uav"]
