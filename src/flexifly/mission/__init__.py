"""FlexiFly layer: mission - routes, battery budgets, module-swap scheduling and the executor.

``plan = plan_mission(legs, station.pad, drone.module.name if drone.module else None)`` then
``MissionExecutor(drone, station).run(plan) -> MissionResult``.
"""
