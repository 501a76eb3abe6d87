#pragma once
// Small scenes shared by the simulation tests.
#include "seil/sim/simulation.h"

namespace seil::testing {

// One 5 cm cube of 0.1 kg named "cube" (object 0) on the table.
inline sim::Simulation cube_scene(sim::SimulationConfig config = {}) {
  const sim::SceneMjcf scene{"cube_scene.xml", {{"cube_scene.xml", R"(<mujoco model="seil">
  <include file="table_scene.xml"/>
  <include file="gripper.xml"/>
  <worldbody>
    <body name="cube" pos="0 0 0.025">
      <freejoint/>
      <geom type="box" size="0.025 0.025 0.025" mass="0.1" rgba="0.8 0.2 0.2 1"/>
    </body>
  </worldbody>
</mujoco>
)"}}};
  return sim::Simulation(scene, {"cube"}, config);
}

// Moves the gripper by repeated steps toward `goal` with the given opening.
inline void move_to(sim::Simulation& sim, const Pose& goal, double p_open, int max_steps = 40) {
  for (int i = 0; i < max_steps; ++i) {
    const Pose p = sim.robot_state().pose;
    sim.step(Action{p_open, goal.x - p.x, goal.y - p.y, goal.z - p.z, wrap_angle(goal.yaw - p.yaw)});
    const Pose q = sim.robot_state().pose;
    if ((q.position() - goal.position()).norm() < 1e-3 && std::abs(wrap_angle(q.yaw - goal.yaw)) < 0.01) return;
  }
}

}  // namespace seil::testing
