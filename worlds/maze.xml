<!-- The maze scene (paper §VI): 40 x 40 x 3 m of 5 m cells, walls 0.2 m thick and
     3 m high, corridors wide enough for a 1.2 m collision radius, and a few
     loops. Plain MJCF: the simulator adds the vehicle itself. -->
<mujoco model="maze">
  <visual>
    <global offwidth="1280" offheight="960"/>
  </visual>
  <asset>
    <material name="floor" rgba="0.55 0.55 0.5 1"/>
    <material name="wall" rgba="0.8 0.75 0.65 1"/>
  </asset>
  <worldbody>
    <geom name="floor" type="plane" size="21 21 0.1" material="floor"/>
    <geom name="outer_south" type="box" pos="0.00 -20.00 1.50" size="20.10 0.10 1.50" material="wall"/>
    <geom name="outer_north" type="box" pos="0.00 20.00 1.50" size="20.10 0.10 1.50" material="wall"/>
    <geom name="outer_west" type="box" pos="-20.00 0.00 1.50" size="0.10 20.10 1.50" material="wall"/>
    <geom name="outer_east" type="box" pos="20.00 0.00 1.50" size="0.10 20.10 1.50" material="wall"/>
    <geom name="wall_0" type="box" pos="-15.00 2.50 1.50" size="0.10 2.60 1.50" material="wall"/>
    <geom name="wall_1" type="box" pos="-15.00 7.50 1.50" size="0.10 2.60 1.50" material="wall"/>
    <geom name="wall_2" type="box" pos="-10.00 -12.50 1.50" size="0.10 2.60 1.50" material="wall"/>
    <geom name="wall_3" type="box" pos="-10.00 -2.50 1.50" size="0.10 2.60 1.50" material="wall"/>
    <geom name="wall_4" type="box" pos="-10.00 2.50 1.50" size="0.10 2.60 1.50" material="wall"/>
    <geom name="wall_5" type="box" pos="-10.00 7.50 1.50" size="0.10 2.60 1.50" material="wall"/>
    <geom name="wall_6" type="box" pos="-5.00 -12.50 1.50" size="0.10 2.60 1.50" material="wall"/>
    <geom name="wall_7" type="box" pos="0.00 -7.50 1.50" size="0.10 2.60 1.50" material="wall"/>
    <geom name="wall_8" type="box" pos="0.00 -2.50 1.50" size="0.10 2.60 1.50" material="wall"/>
    <geom name="wall_9" type="box" pos="0.00 7.50 1.50" size="0.10 2.60 1.50" material="wall"/>
    <geom name="wall_10" type="box" pos="0.00 12.50 1.50" size="0.10 2.60 1.50" material="wall"/>
    <geom name="wall_11" type="box" pos="5.00 2.50 1.50" size="0.10 2.60 1.50" material="wall"/>
    <geom name="wall_12" type="box" pos="5.00 7.50 1.50" size="0.10 2.60 1.50" material="wall"/>
    <geom name="wall_13" type="box" pos="10.00 -2.50 1.50" size="0.10 2.60 1.50" material="wall"/>
    <geom name="wall_14" type="box" pos="10.00 7.50 1.50" size="0.10 2.60 1.50" material="wall"/>
    <geom name="wall_15" type="box" pos="15.00 12.50 1.50" size="0.10 2.60 1.50" material="wall"/>
    <geom name="wall_16" type="box" pos="-17.50 -10.00 1.50" size="2.60 0.10 1.50" material="wall"/>
    <geom name="wall_17" type="box" pos="-12.50 -15.00 1.50" size="2.60 0.10 1.50" material="wall"/>
    <geom name="wall_18" type="box" pos="-12.50 -5.00 1.50" size="2.60 0.10 1.50" material="wall"/>
    <geom name="wall_19" type="box" pos="-12.50 15.00 1.50" size="2.60 0.10 1.50" material="wall"/>
    <geom name="wall_20" type="box" pos="-7.50 -15.00 1.50" size="2.60 0.10 1.50" material="wall"/>
    <geom name="wall_21" type="box" pos="-7.50 15.00 1.50" size="2.60 0.10 1.50" material="wall"/>
    <geom name="wall_22" type="box" pos="-2.50 -10.00 1.50" size="2.60 0.10 1.50" material="wall"/>
    <geom name="wall_23" type="box" pos="-2.50 -5.00 1.50" size="2.60 0.10 1.50" material="wall"/>
    <geom name="wall_24" type="box" pos="-2.50 5.00 1.50" size="2.60 0.10 1.50" material="wall"/>
    <geom name="wall_25" type="box" pos="2.50 -10.00 1.50" size="2.60 0.10 1.50" material="wall"/>
    <geom name="wall_26" type="box" pos="2.50 0.00 1.50" size="2.60 0.10 1.50" material="wall"/>
    <geom name="wall_27" type="box" pos="2.50 15.00 1.50" size="2.60 0.10 1.50" material="wall"/>
    <geom name="wall_28" type="box" pos="7.50 -5.00 1.50" size="2.60 0.10 1.50" material="wall"/>
    <geom name="wall_29" type="box" pos="7.50 10.00 1.50" size="2.60 0.10 1.50" material="wall"/>
    <geom name="wall_30" type="box" pos="7.50 15.00 1.50" size="2.60 0.10 1.50" material="wall"/>
    <geom name="wall_31" type="box" pos="12.50 -15.00 1.50" size="2.60 0.10 1.50" material="wall"/>
    <geom name="wall_32" type="box" pos="12.50 -10.00 1.50" size="2.60 0.10 1.50" material="wall"/>
    <geom name="wall_33" type="box" pos="12.50 0.00 1.50" size="2.60 0.10 1.50" material="wall"/>
    <geom name="wall_34" type="box" pos="12.50 5.00 1.50" size="2.60 0.10 1.50" material="wall"/>
    <geom name="wall_35" type="box" pos="12.50 15.00 1.50" size="2.60 0.10 1.50" material="wall"/>
    <geom name="wall_36" type="box" pos="17.50 -15.00 1.50" size="2.60 0.10 1.50" material="wall"/>
    <geom name="wall_37" type="box" pos="17.50 0.00 1.50" size="2.60 0.10 1.50" material="wall"/>
    <geom name="wall_38" type="box" pos="17.50 10.00 1.50" size="2.60 0.10 1.50" material="wall"/>
  </worldbody>
</mujoco>
