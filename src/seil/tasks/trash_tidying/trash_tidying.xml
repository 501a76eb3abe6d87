<!-- Trash Tidying's scene: three pieces of trash of different shapes and the bin, generated from
     BinGeometry (bin_mjcf, objects.h: the expert drops the pieces at spots inside it and the
     success check tests them against its walls).

     The crumpled ball is the convex hull of 26 points, a sphere of radius 0.022 m whose points
     are pushed in or out by up to a fifth (MuJoCo takes the hull of a mesh given by vertices
     alone, and the depth cameras ray-cast that hull), so that it rests on a facet and does not
     roll away. Its contacts are stiff (solref, solimp; solmix makes them govern the pair): with
     the default soft ones the closing pads sink a centimetre into the hull, the convex collider
     then reports normals 45 degrees off the pad's face, and the squeeze pops the ball out of the
     fingers. The can, 7 cm tall, stands upright; it is two square boxes at 45 degrees (an
     eight-pointed prism 3.8 to 5.4 cm across) rather than a cylinder, because MuJoCo 2.2.2
     collides a cylinder's flat end through the general convex collider, whose single contact
     let a can dropped into the bin rock and now and again launched it; box on box has a
     collider of its own with a patch of contacts. The carton is a flat 8 x 5 x 2.5 cm box.
     Body origins are the pieces' centres, at the height each rests at on the
     table: TrashTidyingTask::reset reads it back from the compiled model. -->
<mujoco model="seil">
  <include file="table_scene.xml"/>
  <include file="gripper.xml"/>
  <include file="trash_bin.xml"/>
  <asset>
    <mesh name="crumpled_ball" vertex="0.0018 -0.0056 0.0195  -0.0079 0.0033 0.0166  0.0128 0.0033 0.0187  -0.0065 -0.0109 0.0133  -0.0034 0.0157 0.0145  0.0133 -0.0104 0.0120  -0.0154 -0.0022 0.0091  0.0128 0.0142 0.0094  0.0002 -0.0169 0.0063  -0.0141 0.0141 0.0059  0.0172 -0.0017 0.0037  -0.0141 -0.0117 0.0023  0.0030 0.0201 0.0010  0.0134 -0.0208 -0.0007  -0.0178 0.0038 -0.0019  0.0163 0.0085 -0.0034  -0.0072 -0.0212 -0.0059  -0.0097 0.0214 -0.0086  0.0183 -0.0087 -0.0092  -0.0171 -0.0062 -0.0101  0.0100 0.0179 -0.0146  0.0030 -0.0134 -0.0112  -0.0142 0.0089 -0.0178  0.0113 0.0012 -0.0157  -0.0056 -0.0072 -0.0161  -0.0005 0.0045 -0.0173"/>
  </asset>
  <worldbody>
    <body name="crumpled_ball" pos="0 0 0.016">
      <freejoint/>
      <geom type="mesh" mesh="crumpled_ball" mass="0.03" solref="0.01 1" solimp="0.95 0.99 0.001" solmix="1000" rgba="0.9 0.9 0.85 1"/>
    </body>
    <body name="can" pos="0 0 0.035">
      <freejoint/>
      <geom type="box" size="0.019 0.019 0.035" mass="0.025" rgba="0.75 0.78 0.8 1"/>
      <geom type="box" size="0.019 0.019 0.035" euler="0 0 45" mass="0.025" rgba="0.75 0.78 0.8 1"/>
    </body>
    <body name="carton" pos="0 0 0.0125">
      <freejoint/>
      <geom type="box" size="0.04 0.025 0.0125" mass="0.05" rgba="0.95 0.75 0.3 1"/>
    </body>
  </worldbody>
</mujoco>
