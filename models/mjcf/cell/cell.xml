<!-- The shop floor: the world frame is the iGPS network frame O_G (SPEC §2), origin at
     the site centre on the floor, z up. Floor, lights and the laser tracker live here;
     transmitters, hexapod, part and fixture are attached by twin/cell/compose.py. -->
<mujoco model="cell">
  <compiler angle="radian" autolimits="true"/>
  <!-- 1 kHz with implicitfast: stable with the stiff hexapod closed chains (FINDINGS). -->
  <option timestep="0.001" integrator="implicitfast"/>
  <visual>
    <!-- The off-screen buffer fits a full 2588 × 1940 measurement-camera frame. -->
    <global offwidth="2588" offheight="1940"/>
    <quality shadowsize="0" offsamples="0"/>
    <headlight ambient="0.35 0.35 0.35" diffuse="0.5 0.5 0.5"/>
    <!-- Clip planes are fractions of the model extent (~10 m): the default near plane
         (0.01 × extent) would cut away the fork ear 130 mm in front of the camera. -->
    <map znear="0.001" zfar="5"/>
  </visual>
  <asset>
    <texture name="grid" type="2d" builtin="checker" rgb1="0.78 0.78 0.76" rgb2="0.7 0.7 0.68"
             width="512" height="512"/>
    <material name="floor" texture="grid" texrepeat="12 10" reflectance="0"/>
  </asset>
  <worldbody>
    <geom name="floor" type="plane" size="6 5 0.05" material="floor" contype="1" conaffinity="8" group="2"/>
    <!-- Shadows cost 2–7× per frame (FINDINGS): lights cast none. -->
    <light name="ceiling1" pos="-3 0 8" dir="0 0 -1" castshadow="false" diffuse="0.5 0.5 0.5"/>
    <light name="ceiling2" pos="3 0 8" dir="0 0 -1" castshadow="false" diffuse="0.5 0.5 0.5"/>
    <!-- Laser tracker (AT901 class) on a tripod; `tracker_head` is the beam's gimbal centre. -->
    <body name="tracker" pos="5 0 1.6">
      <geom name="tracker_head" type="box" size="0.1 0.12 0.15" contype="0" conaffinity="0" group="2" rgba="0.85 0.85 0.8 1"/>
      <geom name="tracker_tripod" type="cylinder" size="0.03 0.72" pos="0 0 -0.87" contype="0" conaffinity="0" group="2" rgba="0.2 0.2 0.2 1"/>
      <site name="tracker_head" group="4" size="0.02"/>
    </body>
  </worldbody>
</mujoco>
