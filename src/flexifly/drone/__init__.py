"""FlexiFly layer: drone - the drone interface, its simulated backend, modules, sensors and the ground station.

Backends are chosen by address: ``DRONES.create("sim://", start=PadPose(...), fields=world.fields)``.
"""

from __future__ import annotations

from flexifly.registry import Registry

DRONES: Registry = Registry(
    "drone",
    {
        "sim": "flexifly.drone.sim:from_address",
        "radio": "flexifly.drone.crazyflie:from_address",
        "udp": "flexifly.drone.crazyflie:from_address",
        "usb": "flexifly.drone.crazyflie:from_address",
    },
)
"""Drone backends by scheme: ``sim://``, and ``radio://`` / ``usb://`` / ``udp://`` (CrazySim) for a Crazyflie."""
