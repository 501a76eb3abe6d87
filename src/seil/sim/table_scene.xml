<!-- What every scene shares: the physics settings, the rendering buffers, the table and the
     light. A task's scene file (tasks/<task>/<task>.xml) includes this file first, then the
     gripper (gripper.xml, generated from the gripper's geometry in gripper.cc), then adds its
     objects. The contact settings were measured reliable for grasping (docs/tasks.md):
     elliptic cone, impratio 10, friction 1 / 0.005 / 0.0001, timestep 0.002 with Euler. -->
<mujoco model="seil">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.002" integrator="Euler" cone="elliptic" impratio="10"/>
  <size njmax="3000" nconmax="600"/>
  <visual>
    <global offwidth="640" offheight="640"/>
    <quality shadowsize="1024"/>
    <map znear="0.01" zfar="20"/>
  </visual>
  <default>
    <geom friction="1 0.005 0.0001" condim="4"/>
  </default>
  <asset>
    <texture name="grid" type="2d" builtin="checker" rgb1="0.80 0.76 0.68" rgb2="0.62 0.58 0.52" width="256" height="256"/>
    <material name="table" texture="grid" texrepeat="8 8"/>
  </asset>
  <worldbody>
    <light pos="0.45 0 1.5" dir="0 0 -1" directional="true" diffuse="0.7 0.7 0.7" specular="0.1 0.1 0.1"/>
    <geom name="table" type="plane" size="1 1 0.01" material="table"/>
  </worldbody>
</mujoco>
