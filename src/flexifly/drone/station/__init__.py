"""Ground stations: ``sim://`` (simulated funnel, conveyor and gripper) and ``serial://`` (Marlin G-code board).

``STATIONS.create("sim://?pad=grooved", pad=PadPose(...))`` or
``STATIONS.create("serial:///dev/ttyUSB0?baud=115200", pad=PadPose(...), slots=[...])``.
"""

from __future__ import annotations

from flexifly.registry import Registry

STATIONS: Registry = Registry(
    "ground station",
    {
        "sim": "flexifly.drone.station.sim:from_address",
        "serial": "flexifly.drone.station.marlin:from_address",
    },
)
