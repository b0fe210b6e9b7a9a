<!-- A small user world the simulator has never been tuned on: two rooms of
     6 x 8 m joined by a 3 m door, one geom of every MJCF type (the mesh a
     wedge). Nothing in it names the vehicle. -->
<mujoco model="two_rooms">
  <asset>
    <mesh name="wedge" vertex="0 0 0  1.2 0 0  0 1.2 0  0 0 1.2"/>
  </asset>
  <worldbody>
    <light pos="0 0 6" dir="0 0 -1"/>
    <geom name="floor" type="plane" size="8 6 0.1" rgba="0.6 0.6 0.6 1"/>
    <geom name="wall_south" type="box" pos="0 -4 1.5" size="6.1 0.1 1.5"/>
    <geom name="wall_north" type="box" pos="0 4 1.5" size="6.1 0.1 1.5"/>
    <geom name="wall_west" type="box" pos="-6 0 1.5" size="0.1 4 1.5"/>
    <geom name="wall_east" type="box" pos="6 0 1.5" size="0.1 4 1.5"/>
    <geom name="divider_south" type="box" pos="0 -2.75 1.5" size="0.1 1.25 1.5"/>
    <geom name="divider_north" type="box" pos="0 2.75 1.5" size="0.1 1.25 1.5"/>
    <geom name="crate" type="box" pos="-4.6 -2.6 0.4" size="0.5 0.5 0.4" euler="0 0 20"/>
    <geom name="ball" type="sphere" pos="-4.8 3.0 0.5" size="0.5"/>
    <geom name="drum" type="cylinder" pos="4.8 -3.0 0.6" size="0.4 0.6"/>
    <geom name="pipe" type="capsule" fromto="2.5 3.7 0.3 5.5 3.7 0.3" size="0.2"/>
    <geom name="boulder" type="ellipsoid" pos="4.9 2.2 0.3" size="0.6 0.4 0.3"/>
    <geom name="ramp" type="mesh" mesh="wedge" pos="-1.5 -3.8 0"/>
  </worldbody>
</mujoco>
