"""habitat-sim goal-image sensors: added, posed, drawn and removed for one render.

The functions take the imported ``habitat_sim`` module (``hs``) and a simulator.

Introduced in notebook 05.
"""

from __future__ import annotations

__all__ = ["GOAL_SENSOR_UUIDS", "remove_sensor", "render_with_temporary_sensors"]

#: uuids of the temporary goal-image sensors (habitat-lab uses one, "instance_imagegoal").
GOAL_SENSOR_UUIDS = (
    "instance_imagegoal_rgb",
    "instance_imagegoal_depth",
    "instance_imagegoal_semantic",
)


def remove_sensor(hs, sim, uuid: str) -> None:
    """Remove sensor ``uuid`` from agent 0 as habitat-lab's ``InstanceImageGoalSensor`` does
    (simulator and agent tables, the scene-graph node, the agent config's spec list).

    Introduced in notebook 05 (shown, not run, without habitat-sim).
    """
    agent = sim.get_agent(0)
    del sim._sensors[uuid]
    hs.bindings.SensorFactory.delete_subtree_sensor(agent.scene_node, uuid)
    del agent._sensors[uuid]
    specs = agent.agent_config.sensor_specifications
    agent.agent_config.sensor_specifications = [s for s in specs if s.uuid != uuid]


def render_with_temporary_sensors(hs, sim, specs, pose) -> dict:
    """Render ``specs`` (CameraSensorSpecs) once from world ``pose`` (a ``SixDOFPose``), then
    remove them and restore the agent: ``{uuid: observation array}``.

    habitat-lab renders the instance image goal the same way: a temporary sensor posed through
    ``sensor_states`` with ``infer_sensor_states=False``, drawn, read and removed, so the
    simulator never keeps more sensors than the agent's own.

    Introduced in notebook 05 (shown, not run, without habitat-sim).
    """
    agent = sim.get_agent(0)
    state = agent.get_state()
    for spec in specs:
        sim.add_sensor(spec, 0)
    out = {}
    try:
        states = {**state.sensor_states, **{spec.uuid: pose for spec in specs}}
        agent.set_state(
            hs.agent.AgentState(state.position, state.rotation, sensor_states=states),
            infer_sensor_states=False,
        )
        for spec in specs:
            sensor = sim._sensors[spec.uuid]
            sensor.draw_observation()
            out[spec.uuid] = sensor.get_observation()
    finally:
        for spec in specs:
            if spec.uuid in sim._sensors:
                remove_sensor(hs, sim, spec.uuid)
        agent.set_state(hs.agent.AgentState(state.position, state.rotation))
    return out
