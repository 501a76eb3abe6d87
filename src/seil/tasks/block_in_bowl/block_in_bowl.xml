<!-- Block in Bowl's scene: a 5 cm cube of 0.1 kg (the reference's cube.urdf), centre at its body
     origin, resting at the origin until BlockInBowlTask::reset places it (reading its half side
     back from the compiled model, cube_half_side), and the bowl, generated from BowlGeometry
     (bowl_mjcf, objects.h: its walls' boxes are computed). -->
<mujoco model="seil">
  <include file="table_scene.xml"/>
  <include file="gripper.xml"/>
  <worldbody>
    <body name="cube" pos="0 0 0.025">
      <freejoint/>
      <geom type="box" size="0.025 0.025 0.025" mass="0.1" rgba="0.85 0.25 0.2 1"/>
    </body>
  </worldbody>
  <include file="bowl.xml"/>
</mujoco>
