<!-- Block Stacking's scene: two 5 cm cubes of 0.1 kg (the reference's cube.urdf) on the table,
     each a root body with a free joint, centre at the body origin. The poses here are the
     cubes resting at the origin; BlockStackingTask::reset places them, reading their half side
     back from the compiled model (cube_half_side), so the cubes' size is written here only. -->
<mujoco model="seil">
  <include file="table_scene.xml"/>
  <include file="gripper.xml"/>
  <default>
    <default class="cube">
      <geom type="box" size="0.025 0.025 0.025" mass="0.1"/>
    </default>
  </default>
  <worldbody>
    <body name="cube_a" pos="0 0 0.025">
      <freejoint/>
      <geom class="cube" rgba="0.85 0.25 0.2 1"/>
    </body>
    <body name="cube_b" pos="0 0 0.025">
      <freejoint/>
      <geom class="cube" rgba="0.2 0.45 0.85 1"/>
    </body>
  </worldbody>
</mujoco>
