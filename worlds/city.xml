<!-- The city scene (paper §VI): a 40 x 40 x 12 m block around a central
     12 x 8 x 8 m building, the reconstruction target. Trees occlude its west
     side, narrow passages (3.5 m) lead past an annex on its east side, and the
     roof carries filigree details: a parapet, roof windows on slender posts,
     chimneys and an antenna. Plain MJCF: the simulator adds the vehicle. -->
<mujoco model="city">
  <visual>
    <global offwidth="1280" offheight="960"/>
  </visual>
  <asset>
    <material name="ground" rgba="0.45 0.5 0.45 1"/>
    <material name="facade" rgba="0.85 0.8 0.7 1"/>
    <material name="trim" rgba="0.5 0.5 0.55 1"/>
    <material name="glass" rgba="0.5 0.7 0.9 1"/>
    <material name="brick" rgba="0.65 0.35 0.3 1"/>
    <material name="bark" rgba="0.4 0.3 0.2 1"/>
    <material name="leaves" rgba="0.25 0.55 0.25 1"/>
  </asset>
  <worldbody>
    <geom name="ground" type="plane" size="21 21 0.1" material="ground"/>
    <!-- the central building: the reconstruction target -->
    <geom name="main_block" type="box" pos="0 0 4" size="6 4 4" material="facade"/>
    <geom name="canopy" type="box" pos="0 -4.6 3" size="2 0.6 0.08" material="trim"/>
    <geom name="pilaster_0" type="box" pos="-5.5 -4.12 4" size="0.2 0.12 4" material="trim"/>
    <geom name="pilaster_1" type="box" pos="-2.75 -4.12 4" size="0.2 0.12 4" material="trim"/>
    <geom name="pilaster_2" type="box" pos="2.75 -4.12 4" size="0.2 0.12 4" material="trim"/>
    <geom name="pilaster_3" type="box" pos="5.5 -4.12 4" size="0.2 0.12 4" material="trim"/>
    <geom name="sill_0_0" type="box" pos="-4.5 4.1 2.2" size="0.7 0.1 0.05" material="trim"/>
    <geom name="sill_0_1" type="box" pos="-4.5 4.1 5.2" size="0.7 0.1 0.05" material="trim"/>
    <geom name="sill_1_0" type="box" pos="-1.5 4.1 2.2" size="0.7 0.1 0.05" material="trim"/>
    <geom name="sill_1_1" type="box" pos="-1.5 4.1 5.2" size="0.7 0.1 0.05" material="trim"/>
    <geom name="sill_2_0" type="box" pos="1.5 4.1 2.2" size="0.7 0.1 0.05" material="trim"/>
    <geom name="sill_2_1" type="box" pos="1.5 4.1 5.2" size="0.7 0.1 0.05" material="trim"/>
    <geom name="sill_3_0" type="box" pos="4.5 4.1 2.2" size="0.7 0.1 0.05" material="trim"/>
    <geom name="sill_3_1" type="box" pos="4.5 4.1 5.2" size="0.7 0.1 0.05" material="trim"/>
    <!-- filigree roof details -->
    <geom name="parapet_s" type="box" pos="0 -3.9 8.4" size="6 0.1 0.4" material="trim"/>
    <geom name="parapet_n" type="box" pos="0 3.9 8.4" size="6 0.1 0.4" material="trim"/>
    <geom name="parapet_w" type="box" pos="-5.9 0 8.4" size="0.1 3.8 0.4" material="trim"/>
    <geom name="parapet_e" type="box" pos="5.9 0 8.4" size="0.1 3.8 0.4" material="trim"/>
    <geom name="roof_block" type="box" pos="-3 0 8.75" size="1.5 2 0.75" material="facade"/>
    <geom name="roofwin_0_glass" type="box" pos="0.8 0 9.0" size="0.8 1.2 0.03" euler="20 0 0" material="glass"/>
    <geom name="roofwin_0_post_0" type="cylinder" pos="0.050000000000000044 -1.1 8.25" size="0.04 0.25" material="trim"/>
    <geom name="roofwin_0_post_1" type="cylinder" pos="1.55 -1.1 8.25" size="0.04 0.25" material="trim"/>
    <geom name="roofwin_0_post_2" type="cylinder" pos="0.050000000000000044 1.1 8.45" size="0.04 0.45" material="trim"/>
    <geom name="roofwin_0_post_3" type="cylinder" pos="1.55 1.1 8.45" size="0.04 0.45" material="trim"/>
    <geom name="roofwin_0_bar" type="capsule" fromto="0.0 0 9.0 1.6 0 9.0" size="0.03" material="trim"/>
    <geom name="roofwin_1_glass" type="box" pos="3.2 0 9.0" size="0.8 1.2 0.03" euler="20 0 0" material="glass"/>
    <geom name="roofwin_1_post_0" type="cylinder" pos="2.45 -1.1 8.25" size="0.04 0.25" material="trim"/>
    <geom name="roofwin_1_post_1" type="cylinder" pos="3.95 -1.1 8.25" size="0.04 0.25" material="trim"/>
    <geom name="roofwin_1_post_2" type="cylinder" pos="2.45 1.1 8.45" size="0.04 0.45" material="trim"/>
    <geom name="roofwin_1_post_3" type="cylinder" pos="3.95 1.1 8.45" size="0.04 0.45" material="trim"/>
    <geom name="roofwin_1_bar" type="capsule" fromto="2.4000000000000004 0 9.0 4.0 0 9.0" size="0.03" material="trim"/>
    <geom name="chimney_0" type="box" pos="5 2.8 8.9" size="0.3 0.3 0.9" material="brick"/>
    <geom name="chimney_1" type="cylinder" pos="5 -2.8 8.7" size="0.25 0.7" material="brick"/>
    <geom name="antenna" type="cylinder" pos="-3 1.2 10" size="0.03 0.5" material="trim"/>
    <geom name="antenna_dish" type="ellipsoid" pos="-3 -1.2 9.75" size="0.4 0.4 0.12" material="trim"/>
    <!-- east: an annex behind narrow passages, a bridge over one of them -->
    <geom name="annex_n" type="box" pos="12 2.75 3" size="2.5 2.25 3" material="brick"/>
    <geom name="annex_s" type="box" pos="12 -4.5 3" size="2.5 2 3" material="brick"/>
    <geom name="bridge" type="box" pos="7.75 2.75 5.5" size="1.75 1.2 0.3" material="trim"/>
    <!-- west: trees occluding the facade -->
    <geom name="tree_0_trunk" type="cylinder" pos="-9.5 -3.5 1.6784734703189186" size="0.2 1.6784734703189186" material="bark"/>
    <geom name="tree_0_crown" type="ellipsoid" pos="-9.5 -3.5 4.50" size="1.63 1.63 1.95" material="leaves"/>
    <geom name="tree_1_trunk" type="cylinder" pos="-10.5 0.5 1.7774663749110595" size="0.2 1.7774663749110595" material="bark"/>
    <geom name="tree_1_crown" type="ellipsoid" pos="-10.5 0.5 4.72" size="1.66 1.66 1.99" material="leaves"/>
    <geom name="tree_2_trunk" type="cylinder" pos="-9.2 3.8 1.9692902280810405" size="0.2 1.9692902280810405" material="bark"/>
    <geom name="tree_2_crown" type="ellipsoid" pos="-9.2 3.8 4.88" size="1.34 1.34 1.61" material="leaves"/>
    <geom name="tree_3_trunk" type="cylinder" pos="-12.5 -1.5 1.5098759936661557" size="0.2 1.5098759936661557" material="bark"/>
    <geom name="tree_3_crown" type="ellipsoid" pos="-12.5 -1.5 4.28" size="1.80 1.80 2.16" material="leaves"/>
    <geom name="tree_4_trunk" type="cylinder" pos="-12.8 3.0 1.6945155107460057" size="0.2 1.6945155107460057" material="bark"/>
    <geom name="tree_4_crown" type="ellipsoid" pos="-12.8 3.0 4.40" size="1.44 1.44 1.73" material="leaves"/>
    <geom name="tree_5_trunk" type="cylinder" pos="-11.8 -5.5 2.246733626632847" size="0.2 2.246733626632847" material="bark"/>
    <geom name="tree_5_crown" type="ellipsoid" pos="-11.8 -5.5 5.60" size="1.58 1.58 1.90" material="leaves"/>
    <!-- the rest of the block -->
    <geom name="house_nw" type="box" pos="-14 14 2.5" size="3 3 2.5" material="brick"/>
    <geom name="house_ne" type="box" pos="14 14 3.5" size="3 2.5 3.5" material="facade"/>
    <geom name="tower_se" type="cylinder" pos="14 -14 5" size="2 5" material="facade"/>
    <geom name="kiosk_sw" type="box" pos="-14 -13 1.2" size="1.5 1 1.2" material="trim"/>
    <geom name="lamp_0" type="capsule" fromto="-3 -9 0 -3 -9 4" size="0.08" material="trim"/>
    <geom name="lamp_1" type="capsule" fromto="3 -9 0 3 -9 4" size="0.08" material="trim"/>
    <geom name="bench" type="box" pos="0 -9 0.25" size="1 0.3 0.25" material="bark"/>
    <geom name="fountain" type="cylinder" pos="0 10 0.4" size="1.8 0.4" material="trim"/>
    <geom name="fountain_jet" type="sphere" pos="0 10 1.2" size="0.4" material="glass"/>
  </worldbody>
</mujoco>
