"""FlexiFly layer: sim - where the simulator is wired up (see docs/architecture.md, "The information barrier").

This layer holds the simulated :class:`~flexifly.world.world.World` and builds the simulated devices on it (the
drone, the ground station, the ceiling cameras, the simulator's label channel and static sensors), stages a seeded
trial behind a command and scores the answer against its truth. It hands the assistant only a floor plan and device
handles; the assistant, mission and vision layers below cannot import a simulator-truth module (pyproject.toml's
import contract).
"""
