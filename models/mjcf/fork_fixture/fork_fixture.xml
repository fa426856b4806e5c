<!-- The fixed part: the fuselage-side structure with three forks (clevises). Each fork has
     two ears with coaxial pin holes, four plunger sleeves in the far ear, a measurement
     camera looking along the hole axis through the near ear, and a monitoring camera.
     Frame `fixture` = the part frame at the docked target pose, so fork k sits exactly where
     lug k docks. Fork frame: hole centre mid-gap, axes as `part`: hole axis y, insertion
     along −x. Numbers are the default scenario's; twin/cell/compose.py rewrites them.
     Derivations: README.md. -->
<mujoco model="fork_fixture">
  <compiler angle="radian" meshdir="assets" autolimits="true"/>

  <default>
    <default class="fixture">
      <site group="4" size="0.005" rgba="0.9 0.6 0.1 1"/>
      <default class="visual">
        <geom contype="0" conaffinity="0" group="2" density="0"/>
      </default>
      <default class="ear_collision">
        <geom type="box" contype="4" conaffinity="2" group="3" rgba="0.2 0.2 0.9 0.4"/>
      </default>
      <!-- Spring plunger (Keyence GT2-S5 class, air-retract): a rod on a slide along its
           body z (+y of the fork, towards the lug face), pushed out by a preloaded spring,
           pulled back by an air actuator. The tip touches only lugs (conaffinity 2 =
           the lug boxes' contype); its priority makes its stiff solref/solimp the
           contact's, which keeps the tip's sink into the face below 0.1 µm. Priority
           also makes its condim and friction the contact's: condim 3 and the default
           friction are what MuJoCo 4.0's mixing (maximum of the two) gave the
           tip-on-lug contact this was validated with.
           Numbers: README.md; compose.py rewrites them from the scenario. -->
      <default class="plunger">
        <joint type="slide" axis="0 0 1" range="0 0.005" stiffness="100" springref="0.01115"
               damping="3" armature="0.002" solreflimit="0.002 1" solimplimit="0.99 0.999 1e-5"/>
        <geom type="capsule" contype="0" conaffinity="0" group="2" rgba="0.75 0.75 0.78 1" mass="0.015"/>
        <general gainprm="-3" ctrlrange="0 1" ctrllimited="true"/>
        <default class="plunger_tip">
          <geom type="sphere" size="0.0015" contype="0" conaffinity="2" condim="3" priority="1" group="3"
                solref="0.002 1" solimp="0.9999 0.9999 1e-6" rgba="0.9 0.1 0.1 1" mass="0.005"/>
        </default>
      </default>
    </default>
  </default>

  <asset>
    <mesh name="ear" file="ear.obj"/>
    <material name="fork" rgba="0.35 0.37 0.42 1" specular="0.5"/>
    <material name="sleeve" rgba="0.8 0.7 0.2 1"/>
    <material name="structure" rgba="0.6 0.62 0.55 1"/>
  </asset>

  <worldbody>
    <body name="fixture" childclass="fixture">
      <geom name="frame_wall" class="visual" type="box" size="0.05 1.2 0.45" pos="-2.27 0 1.2" material="structure"/>
      <geom name="frame_foot" class="visual" type="box" size="0.4 1.2 0.05" pos="-2.6 0 -1.51" material="structure"/>
      <body name="fork1" pos="-2.1 -0.7 1.2">
        <site name="fork1_hole"/>
        <geom name="fork1_ear_near_visual" class="visual" type="mesh" mesh="ear" pos="0 0.02015 0" material="fork"/>
        <geom name="fork1_ear_far_visual" class="visual" type="mesh" mesh="ear" pos="0 -0.02015 0" material="fork"/>
        <geom name="fork1_ear_near" class="ear_collision" size="0.08 0.01 0.04" pos="-0.04 0.02015 0"/>
        <geom name="fork1_ear_far" class="ear_collision" size="0.08 0.01 0.04" pos="-0.04 -0.02015 0"/>
        <geom name="fork1_bottom" class="ear_collision" size="0.015 0.01015 0.04" pos="-0.105 0 0"/>
        <geom name="fork1_clevis" class="visual" type="box" size="0.05 0.03015 0.04" pos="-0.17 0 0" material="fork"/>
        <site name="fork1_plunger1" pos="0.022627 -0.03015 0.022627" zaxis="0 1 0"/>
        <body name="fork1_plunger1" pos="0.022627 -0.03015 0.022627" zaxis="0 1 0" childclass="plunger">
          <joint name="fork1_plunger1_slide"/>
          <geom name="fork1_plunger1_rod" fromto="0 0 -0.03 0 0 0.0175" size="0.0012"/>
          <geom name="fork1_plunger1_tip" class="plunger_tip" pos="0 0 0.0175"/>
        </body>
        <geom name="fork1_sleeve1" class="visual" type="cylinder" size="0.006 0.02" pos="0.022627 -0.03015 0.022627" zaxis="0 1 0" material="sleeve"/>
        <site name="fork1_plunger2" pos="-0.022627 -0.03015 0.022627" zaxis="0 1 0"/>
        <body name="fork1_plunger2" pos="-0.022627 -0.03015 0.022627" zaxis="0 1 0" childclass="plunger">
          <joint name="fork1_plunger2_slide"/>
          <geom name="fork1_plunger2_rod" fromto="0 0 -0.03 0 0 0.0175" size="0.0012"/>
          <geom name="fork1_plunger2_tip" class="plunger_tip" pos="0 0 0.0175"/>
        </body>
        <geom name="fork1_sleeve2" class="visual" type="cylinder" size="0.006 0.02" pos="-0.022627 -0.03015 0.022627" zaxis="0 1 0" material="sleeve"/>
        <site name="fork1_plunger3" pos="-0.022627 -0.03015 -0.022627" zaxis="0 1 0"/>
        <body name="fork1_plunger3" pos="-0.022627 -0.03015 -0.022627" zaxis="0 1 0" childclass="plunger">
          <joint name="fork1_plunger3_slide"/>
          <geom name="fork1_plunger3_rod" fromto="0 0 -0.03 0 0 0.0175" size="0.0012"/>
          <geom name="fork1_plunger3_tip" class="plunger_tip" pos="0 0 0.0175"/>
        </body>
        <geom name="fork1_sleeve3" class="visual" type="cylinder" size="0.006 0.02" pos="-0.022627 -0.03015 -0.022627" zaxis="0 1 0" material="sleeve"/>
        <site name="fork1_plunger4" pos="0.022627 -0.03015 -0.022627" zaxis="0 1 0"/>
        <body name="fork1_plunger4" pos="0.022627 -0.03015 -0.022627" zaxis="0 1 0" childclass="plunger">
          <joint name="fork1_plunger4_slide"/>
          <geom name="fork1_plunger4_rod" fromto="0 0 -0.03 0 0 0.0175" size="0.0012"/>
          <geom name="fork1_plunger4_tip" class="plunger_tip" pos="0 0 0.0175"/>
        </body>
        <geom name="fork1_sleeve4" class="visual" type="cylinder" size="0.006 0.02" pos="0.022627 -0.03015 -0.022627" zaxis="0 1 0" material="sleeve"/>
        <geom name="fork1_camera_housing" class="visual" type="box" size="0.03 0.025 0.025" pos="0 0.175 0" rgba="0.1 0.1 0.1 1"/>
        <camera name="fork1_measure" pos="0 0.15 0" xyaxes="-1 0 0 0 0 1"
                sensorsize="0.0056936 0.004268" focal="0.008 0.008" resolution="2588 1940"/>
        <camera name="fork1_monitor" pos="0.25 0 0.3" xyaxes="0 1 0 -0.3 0 0.23" fovy="45" resolution="1280 960"/>
      </body>
      <body name="fork2" pos="-2.1 0.0 1.4">
        <site name="fork2_hole"/>
        <geom name="fork2_ear_near_visual" class="visual" type="mesh" mesh="ear" pos="0 0.02015 0" material="fork"/>
        <geom name="fork2_ear_far_visual" class="visual" type="mesh" mesh="ear" pos="0 -0.02015 0" material="fork"/>
        <geom name="fork2_ear_near" class="ear_collision" size="0.08 0.01 0.04" pos="-0.04 0.02015 0"/>
        <geom name="fork2_ear_far" class="ear_collision" size="0.08 0.01 0.04" pos="-0.04 -0.02015 0"/>
        <geom name="fork2_bottom" class="ear_collision" size="0.015 0.01015 0.04" pos="-0.105 0 0"/>
        <geom name="fork2_clevis" class="visual" type="box" size="0.05 0.03015 0.04" pos="-0.17 0 0" material="fork"/>
        <site name="fork2_plunger1" pos="0.022627 -0.03015 0.022627" zaxis="0 1 0"/>
        <body name="fork2_plunger1" pos="0.022627 -0.03015 0.022627" zaxis="0 1 0" childclass="plunger">
          <joint name="fork2_plunger1_slide"/>
          <geom name="fork2_plunger1_rod" fromto="0 0 -0.03 0 0 0.0175" size="0.0012"/>
          <geom name="fork2_plunger1_tip" class="plunger_tip" pos="0 0 0.0175"/>
        </body>
        <geom name="fork2_sleeve1" class="visual" type="cylinder" size="0.006 0.02" pos="0.022627 -0.03015 0.022627" zaxis="0 1 0" material="sleeve"/>
        <site name="fork2_plunger2" pos="-0.022627 -0.03015 0.022627" zaxis="0 1 0"/>
        <body name="fork2_plunger2" pos="-0.022627 -0.03015 0.022627" zaxis="0 1 0" childclass="plunger">
          <joint name="fork2_plunger2_slide"/>
          <geom name="fork2_plunger2_rod" fromto="0 0 -0.03 0 0 0.0175" size="0.0012"/>
          <geom name="fork2_plunger2_tip" class="plunger_tip" pos="0 0 0.0175"/>
        </body>
        <geom name="fork2_sleeve2" class="visual" type="cylinder" size="0.006 0.02" pos="-0.022627 -0.03015 0.022627" zaxis="0 1 0" material="sleeve"/>
        <site name="fork2_plunger3" pos="-0.022627 -0.03015 -0.022627" zaxis="0 1 0"/>
        <body name="fork2_plunger3" pos="-0.022627 -0.03015 -0.022627" zaxis="0 1 0" childclass="plunger">
          <joint name="fork2_plunger3_slide"/>
          <geom name="fork2_plunger3_rod" fromto="0 0 -0.03 0 0 0.0175" size="0.0012"/>
          <geom name="fork2_plunger3_tip" class="plunger_tip" pos="0 0 0.0175"/>
        </body>
        <geom name="fork2_sleeve3" class="visual" type="cylinder" size="0.006 0.02" pos="-0.022627 -0.03015 -0.022627" zaxis="0 1 0" material="sleeve"/>
        <site name="fork2_plunger4" pos="0.022627 -0.03015 -0.022627" zaxis="0 1 0"/>
        <body name="fork2_plunger4" pos="0.022627 -0.03015 -0.022627" zaxis="0 1 0" childclass="plunger">
          <joint name="fork2_plunger4_slide"/>
          <geom name="fork2_plunger4_rod" fromto="0 0 -0.03 0 0 0.0175" size="0.0012"/>
          <geom name="fork2_plunger4_tip" class="plunger_tip" pos="0 0 0.0175"/>
        </body>
        <geom name="fork2_sleeve4" class="visual" type="cylinder" size="0.006 0.02" pos="0.022627 -0.03015 -0.022627" zaxis="0 1 0" material="sleeve"/>
        <geom name="fork2_camera_housing" class="visual" type="box" size="0.03 0.025 0.025" pos="0 0.175 0" rgba="0.1 0.1 0.1 1"/>
        <camera name="fork2_measure" pos="0 0.15 0" xyaxes="-1 0 0 0 0 1"
                sensorsize="0.0056936 0.004268" focal="0.008 0.008" resolution="2588 1940"/>
        <camera name="fork2_monitor" pos="0.25 0 0.3" xyaxes="0 1 0 -0.3 0 0.23" fovy="45" resolution="1280 960"/>
      </body>
      <body name="fork3" pos="-2.1 0.7 1.2">
        <site name="fork3_hole"/>
        <geom name="fork3_ear_near_visual" class="visual" type="mesh" mesh="ear" pos="0 0.02015 0" material="fork"/>
        <geom name="fork3_ear_far_visual" class="visual" type="mesh" mesh="ear" pos="0 -0.02015 0" material="fork"/>
        <geom name="fork3_ear_near" class="ear_collision" size="0.08 0.01 0.04" pos="-0.04 0.02015 0"/>
        <geom name="fork3_ear_far" class="ear_collision" size="0.08 0.01 0.04" pos="-0.04 -0.02015 0"/>
        <geom name="fork3_bottom" class="ear_collision" size="0.015 0.01015 0.04" pos="-0.105 0 0"/>
        <geom name="fork3_clevis" class="visual" type="box" size="0.05 0.03015 0.04" pos="-0.17 0 0" material="fork"/>
        <site name="fork3_plunger1" pos="0.022627 -0.03015 0.022627" zaxis="0 1 0"/>
        <body name="fork3_plunger1" pos="0.022627 -0.03015 0.022627" zaxis="0 1 0" childclass="plunger">
          <joint name="fork3_plunger1_slide"/>
          <geom name="fork3_plunger1_rod" fromto="0 0 -0.03 0 0 0.0175" size="0.0012"/>
          <geom name="fork3_plunger1_tip" class="plunger_tip" pos="0 0 0.0175"/>
        </body>
        <geom name="fork3_sleeve1" class="visual" type="cylinder" size="0.006 0.02" pos="0.022627 -0.03015 0.022627" zaxis="0 1 0" material="sleeve"/>
        <site name="fork3_plunger2" pos="-0.022627 -0.03015 0.022627" zaxis="0 1 0"/>
        <body name="fork3_plunger2" pos="-0.022627 -0.03015 0.022627" zaxis="0 1 0" childclass="plunger">
          <joint name="fork3_plunger2_slide"/>
          <geom name="fork3_plunger2_rod" fromto="0 0 -0.03 0 0 0.0175" size="0.0012"/>
          <geom name="fork3_plunger2_tip" class="plunger_tip" pos="0 0 0.0175"/>
        </body>
        <geom name="fork3_sleeve2" class="visual" type="cylinder" size="0.006 0.02" pos="-0.022627 -0.03015 0.022627" zaxis="0 1 0" material="sleeve"/>
        <site name="fork3_plunger3" pos="-0.022627 -0.03015 -0.022627" zaxis="0 1 0"/>
        <body name="fork3_plunger3" pos="-0.022627 -0.03015 -0.022627" zaxis="0 1 0" childclass="plunger">
          <joint name="fork3_plunger3_slide"/>
          <geom name="fork3_plunger3_rod" fromto="0 0 -0.03 0 0 0.0175" size="0.0012"/>
          <geom name="fork3_plunger3_tip" class="plunger_tip" pos="0 0 0.0175"/>
        </body>
        <geom name="fork3_sleeve3" class="visual" type="cylinder" size="0.006 0.02" pos="-0.022627 -0.03015 -0.022627" zaxis="0 1 0" material="sleeve"/>
        <site name="fork3_plunger4" pos="0.022627 -0.03015 -0.022627" zaxis="0 1 0"/>
        <body name="fork3_plunger4" pos="0.022627 -0.03015 -0.022627" zaxis="0 1 0" childclass="plunger">
          <joint name="fork3_plunger4_slide"/>
          <geom name="fork3_plunger4_rod" fromto="0 0 -0.03 0 0 0.0175" size="0.0012"/>
          <geom name="fork3_plunger4_tip" class="plunger_tip" pos="0 0 0.0175"/>
        </body>
        <geom name="fork3_sleeve4" class="visual" type="cylinder" size="0.006 0.02" pos="0.022627 -0.03015 -0.022627" zaxis="0 1 0" material="sleeve"/>
        <geom name="fork3_camera_housing" class="visual" type="box" size="0.03 0.025 0.025" pos="0 0.175 0" rgba="0.1 0.1 0.1 1"/>
        <camera name="fork3_measure" pos="0 0.15 0" xyaxes="-1 0 0 0 0 1"
                sensorsize="0.0056936 0.004268" focal="0.008 0.008" resolution="2588 1940"/>
        <camera name="fork3_monitor" pos="0.25 0 0.3" xyaxes="0 1 0 -0.3 0 0.23" fovy="45" resolution="1280 960"/>
      </body>
    </body>
  </worldbody>

  <actuator>
    <general name="fork1_plunger1_air" class="plunger" joint="fork1_plunger1_slide"/>
    <general name="fork1_plunger2_air" class="plunger" joint="fork1_plunger2_slide"/>
    <general name="fork1_plunger3_air" class="plunger" joint="fork1_plunger3_slide"/>
    <general name="fork1_plunger4_air" class="plunger" joint="fork1_plunger4_slide"/>
    <general name="fork2_plunger1_air" class="plunger" joint="fork2_plunger1_slide"/>
    <general name="fork2_plunger2_air" class="plunger" joint="fork2_plunger2_slide"/>
    <general name="fork2_plunger3_air" class="plunger" joint="fork2_plunger3_slide"/>
    <general name="fork2_plunger4_air" class="plunger" joint="fork2_plunger4_slide"/>
    <general name="fork3_plunger1_air" class="plunger" joint="fork3_plunger1_slide"/>
    <general name="fork3_plunger2_air" class="plunger" joint="fork3_plunger2_slide"/>
    <general name="fork3_plunger3_air" class="plunger" joint="fork3_plunger3_slide"/>
    <general name="fork3_plunger4_air" class="plunger" joint="fork3_plunger4_slide"/>
  </actuator>

  <sensor>
    <jointpos name="fork1_plunger1_reading" joint="fork1_plunger1_slide"/>
    <jointpos name="fork1_plunger2_reading" joint="fork1_plunger2_slide"/>
    <jointpos name="fork1_plunger3_reading" joint="fork1_plunger3_slide"/>
    <jointpos name="fork1_plunger4_reading" joint="fork1_plunger4_slide"/>
    <jointpos name="fork2_plunger1_reading" joint="fork2_plunger1_slide"/>
    <jointpos name="fork2_plunger2_reading" joint="fork2_plunger2_slide"/>
    <jointpos name="fork2_plunger3_reading" joint="fork2_plunger3_slide"/>
    <jointpos name="fork2_plunger4_reading" joint="fork2_plunger4_slide"/>
    <jointpos name="fork3_plunger1_reading" joint="fork3_plunger1_slide"/>
    <jointpos name="fork3_plunger2_reading" joint="fork3_plunger2_slide"/>
    <jointpos name="fork3_plunger3_reading" joint="fork3_plunger3_slide"/>
    <jointpos name="fork3_plunger4_reading" joint="fork3_plunger4_slide"/>
  </sensor>
</mujoco>
