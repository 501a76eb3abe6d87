<!-- Shoe Packing's scene: the shoe rack, generated from ShoeRackGeometry (shoe_rack_mjcf,
     objects.h: the expert and the success check put the slots on its board), and two shoes.

     A shoe is made of boxes (the reference's shoe_right mesh is about 0.037 x 0.10 x 0.042 m):
     a sole, a full-height heel and quarter at the back, a lower vamp and a narrower, lower toe
     cap at the front, so that toe and heel differ in the cloud. Frame: origin at the middle of
     the sole's underside, +y towards the toe, x across; the gripper grasps it across x at the
     origin, where both sides are flat and full width from the sole up to the vamp. Heights:
     sole 0.24, vamp 0.76 and toe cap 0.57 of the heel's 0.042 m; the toe cap's radius is 0.45 of
     the width and its front meets the sole's toe end. The 0.4 kg are shared in proportion to
     volume, so that the centre of mass sits towards the heel. The sole is one box, square-toed:
     a flat box face on the rack gives a patch of contacts with vertical normals, whereas a
     rounded (cylinder) sole end touched through the convex collider's single, leaning contact
     and sent dropped shoes sliding. Nothing in C++ uses these sizes: the expert grasps at the
     shoe's origin. -->
<mujoco model="seil">
  <include file="table_scene.xml"/>
  <include file="gripper.xml"/>
  <include file="shoe_rack.xml"/>
  <default>
    <default class="shoe_sole">
      <geom type="box" size="0.0185 0.05 0.00504" pos="0 0 0.00504" mass="0.1124547549"/>
    </default>
    <default class="shoe_heel">
      <geom type="box" size="0.0185 0.025 0.01596" pos="0 -0.025 0.02604" mass="0.1780533619"/>
    </default>
    <default class="shoe_vamp">
      <geom type="box" size="0.0185 0.015 0.01092" pos="0 0.015 0.021" mass="0.0730955907"/>
    </default>
    <default class="shoe_toe">
      <geom type="cylinder" size="0.01665" fromto="0 0.0315 0.01008 0 0.0315 0.02394" mass="0.03639629244"/>
    </default>
  </default>
  <worldbody>
    <body name="shoe_a">
      <freejoint/>
      <geom class="shoe_sole" rgba="0.85 0.2 0.2 1"/>
      <geom class="shoe_heel" rgba="0.85 0.2 0.2 1"/>
      <geom class="shoe_vamp" rgba="0.85 0.2 0.2 1"/>
      <geom class="shoe_toe" rgba="0.85 0.2 0.2 1"/>
    </body>
    <body name="shoe_b">
      <freejoint/>
      <geom class="shoe_sole" rgba="0.2 0.35 0.8 1"/>
      <geom class="shoe_heel" rgba="0.2 0.35 0.8 1"/>
      <geom class="shoe_vamp" rgba="0.2 0.35 0.8 1"/>
      <geom class="shoe_toe" rgba="0.2 0.35 0.8 1"/>
    </body>
  </worldbody>
</mujoco>
