<!-- Drawer Opening's scene: the cabinet, generated from CabinetGeometry (cabinet_mjcf,
     objects.h), since the expert aims at its handle from the same dimensions. -->
<mujoco model="seil">
  <include file="table_scene.xml"/>
  <include file="gripper.xml"/>
  <include file="cabinet.xml"/>
</mujoco>
