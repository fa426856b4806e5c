<!-- The inspection AGV (gantry paper): a chassis on planar joints (x, y, yaw) carrying a
     rectangular 3-axis servo gantry whose Z quill holds a laser-tracker SMR. Frame `agv`:
     chassis centre on the floor, x forward. Axis strokes and masses: README.md. -->
<mujoco model="agv_gantry">
  <compiler angle="radian" autolimits="true"/>

  <default>
    <default class="agv">
      <geom contype="0" conaffinity="0" group="2" rgba="0.2 0.45 0.75 1"/>
      <site group="4" size="0.01"/>
      <default class="planar">
        <joint damping="4000" armature="50"/>
      </default>
      <default class="axis">
        <joint type="slide" damping="200" armature="5"/>
        <position kp="2e5" kv="4e3" forcerange="-3000 3000"/>
      </default>
    </default>
  </default>

  <worldbody>
    <body name="agv" childclass="agv">
      <joint name="agv_x" class="planar" type="slide" axis="1 0 0"/>
      <joint name="agv_y" class="planar" type="slide" axis="0 1 0"/>
      <joint name="agv_yaw" class="planar" type="hinge" axis="0 0 1"/>
      <!-- A portal chassis: two side members on wheels straddle the product's fixture. -->
      <geom name="side_left" type="box" size="0.8 0.08 0.2" pos="0 0.62 0.25" mass="450"/>
      <geom name="side_right" type="box" size="0.8 0.08 0.2" pos="0 -0.62 0.25" mass="450"/>
      <geom name="post_fl" type="box" size="0.04 0.04 0.6" pos="0.72 0.62 1.05" mass="15"/>
      <geom name="post_fr" type="box" size="0.04 0.04 0.6" pos="0.72 -0.62 1.05" mass="15"/>
      <geom name="post_rl" type="box" size="0.04 0.04 0.6" pos="-0.72 0.62 1.05" mass="15"/>
      <geom name="post_rr" type="box" size="0.04 0.04 0.6" pos="-0.72 -0.62 1.05" mass="15"/>
      <geom name="rail_l" type="box" size="0.8 0.04 0.04" pos="0 0.62 1.69" mass="20"/>
      <geom name="rail_r" type="box" size="0.8 0.04 0.04" pos="0 -0.62 1.69" mass="20"/>
      <site name="agv_reference" pos="0 0 0.45"/>
      <!-- X bridge runs along the rails: 1.0 m stroke (station pitch d of eq. 2–3). -->
      <body name="gantry_x" pos="-0.5 0 1.69">
        <joint name="gantry_x" class="axis" axis="1 0 0" range="0 1.0"/>
        <geom name="bridge" type="box" size="0.05 0.66 0.05" mass="40" rgba="0.85 0.85 0.85 1"/>
        <!-- Y carriage: 0.8 m stroke across the bridge. -->
        <body name="gantry_y" pos="0 -0.4 -0.08">
          <joint name="gantry_y" class="axis" axis="0 1 0" range="0 0.8"/>
          <geom name="carriage" type="box" size="0.07 0.07 0.04" mass="15" rgba="0.3 0.3 0.3 1"/>
          <!-- Z quill: 0.5 m stroke, downwards. -->
          <body name="gantry_z" pos="0 0 0">
            <joint name="gantry_z" class="axis" axis="0 0 1" range="-0.5 0"/>
            <geom name="quill" type="box" size="0.025 0.025 0.3" pos="0 0 -0.3" mass="8" rgba="0.7 0.7 0.7 1"/>
            <!-- 1.5" SMR: radius 19.05 mm, centre 20 mm below the quill nose. -->
            <body name="smr" pos="0 0 -0.6395">
              <geom name="smr_ball" type="sphere" size="0.01905" mass="0.17" contype="8" conaffinity="1"
                    group="2" rgba="0.95 0.95 0.95 1"/>
              <site name="smr_centre"/>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <actuator>
    <velocity name="agv_x" joint="agv_x" kv="5e5" forcerange="-20000 20000"/>
    <velocity name="agv_y" joint="agv_y" kv="5e5" forcerange="-20000 20000"/>
    <velocity name="agv_yaw" joint="agv_yaw" kv="5e5" forcerange="-20000 20000"/>
    <position name="gantry_x" class="axis" joint="gantry_x"/>
    <position name="gantry_y" class="axis" joint="gantry_y"/>
    <position name="gantry_z" class="axis" joint="gantry_z"/>
  </actuator>

  <sensor>
    <!-- wheel odometry of the chassis (the parked AGV's position hold uses it) -->
    <jointpos name="agv_x_odometry" joint="agv_x"/>
    <jointpos name="agv_y_odometry" joint="agv_y"/>
    <jointpos name="agv_yaw_odometry" joint="agv_yaw"/>
    <jointpos name="gantry_x_encoder" joint="gantry_x"/>
    <jointpos name="gantry_y_encoder" joint="gantry_y"/>
    <jointpos name="gantry_z_encoder" joint="gantry_z"/>
  </sensor>
</mujoco>
