<!-- A 6-UPS Stewart–Gough hexapod on its carrier AGV: universal joint at the base, an
     actuated prismatic leg, a ball joint at the platform closed by an equality `connect`.
     Numbers are the default scenario's (scenarios/fork_lug_docking.toml); the cell builder
     (twin/cell/compose.py) rewrites every one of them from the scenario, as-built anchor
     errors included. Derivations: README.md in this folder. -->
<mujoco model="hexapod">
  <compiler angle="radian" autolimits="true"/>

  <default>
    <default class="hexapod">
      <geom contype="0" conaffinity="0" group="2" rgba="0.55 0.57 0.6 1"/>
      <site group="4" size="0.01"/>
      <!-- Stiff closed chains: with MuJoCo's default connect softness the platform sagged
           7.7 mm; these settings held 0.15 µm (../../../../shared/FINDINGS.md). -->
      <equality solref="0.002 1" solimp="0.9999 0.9999 1e-5"/>
      <default class="universal">
        <joint type="hinge" range="-0.7 0.7" damping="5" armature="0.05"/>
      </default>
      <default class="leg_slide">
        <!-- armature: ball-screw inertia reflected to the leg (≈200 kg); without it light
             slides diverge under stiff constraints. Range: ±stroke/2. -->
        <joint type="slide" axis="0 0 1" range="-0.125 0.125" armature="200" damping="0"/>
      </default>
      <default class="leg_housing">
        <geom type="cylinder" size="0.045 0.3" pos="0 0 0.3" mass="12" rgba="0.3 0.32 0.36 1"/>
      </default>
      <default class="leg_rod">
        <geom type="cylinder" size="0.028 0.3" mass="8" rgba="0.8 0.8 0.82 1"/>
      </default>
      <default class="leg_servo">
        <!-- Position loop with integral action: kp is the servo stiffness, ki removes the
             static sag under the payload, imax bounds the integral's force (anti-wind-up). -->
        <pid kp="2e+07" kv="200000" ki="2e+08" imax="20000" forcerange="-20000 20000"/>
      </default>
    </default>
  </default>

  <worldbody>
    <!-- `base`: plane of the universal-joint centres, on the carrier AGV's deck. -->
    <body name="base" childclass="hexapod">
      <geom name="carrier" type="box" size="0.95 0.8 0.25" pos="0 0 -0.25" rgba="0.95 0.65 0.1 1"/>
      <geom name="base_plate" type="cylinder" size="0.85 0.015" pos="0 0 -0.015"/>
      <body name="leg1" pos="0.738605815 -0.130236133 0" quat="0.974362279 0.116586492 -0.192420734 0">
        <joint name="leg1_u1" class="universal" axis="1 0 0"/>
        <joint name="leg1_u2" class="universal" axis="0 1 0"/>
        <geom name="leg1_housing" class="leg_housing"/>
        <body name="leg1_rod">
          <joint name="leg1_slide" class="leg_slide"/>
          <geom name="leg1_rod" class="leg_rod" pos="0 0 0.812639505"/>
          <site name="leg1_top" pos="0 0 1.1126395"/>
        </body>
      </body>
      <body name="leg2" pos="0.738605815 0.130236133 0" quat="0.974362279 -0.116586492 -0.192420734 0">
        <joint name="leg2_u1" class="universal" axis="1 0 0"/>
        <joint name="leg2_u2" class="universal" axis="0 1 0"/>
        <geom name="leg2_housing" class="leg_housing"/>
        <body name="leg2_rod">
          <joint name="leg2_slide" class="leg_slide"/>
          <geom name="leg2_rod" class="leg_rod" pos="0 0 0.812639505"/>
          <site name="leg2_top" pos="0 0 1.1126395"/>
        </body>
      </body>
      <body name="leg3" pos="-0.256515107 0.704769466 0" quat="0.974362279 0.108347998 0.197177231 0">
        <joint name="leg3_u1" class="universal" axis="1 0 0"/>
        <joint name="leg3_u2" class="universal" axis="0 1 0"/>
        <geom name="leg3_housing" class="leg_housing"/>
        <body name="leg3_rod">
          <joint name="leg3_slide" class="leg_slide"/>
          <geom name="leg3_rod" class="leg_rod" pos="0 0 0.812639505"/>
          <site name="leg3_top" pos="0 0 1.1126395"/>
        </body>
      </body>
      <body name="leg4" pos="-0.482090707 0.574533332 0" quat="0.974362279 0.22493449 -0.00475649682 0">
        <joint name="leg4_u1" class="universal" axis="1 0 0"/>
        <joint name="leg4_u2" class="universal" axis="0 1 0"/>
        <geom name="leg4_housing" class="leg_housing"/>
        <body name="leg4_rod">
          <joint name="leg4_slide" class="leg_slide"/>
          <geom name="leg4_rod" class="leg_rod" pos="0 0 0.812639505"/>
          <site name="leg4_top" pos="0 0 1.1126395"/>
        </body>
      </body>
      <body name="leg5" pos="-0.482090707 -0.574533332 0" quat="0.974362279 -0.22493449 -0.00475649682 0">
        <joint name="leg5_u1" class="universal" axis="1 0 0"/>
        <joint name="leg5_u2" class="universal" axis="0 1 0"/>
        <geom name="leg5_housing" class="leg_housing"/>
        <body name="leg5_rod">
          <joint name="leg5_slide" class="leg_slide"/>
          <geom name="leg5_rod" class="leg_rod" pos="0 0 0.812639505"/>
          <site name="leg5_top" pos="0 0 1.1126395"/>
        </body>
      </body>
      <body name="leg6" pos="-0.256515107 -0.704769466 0" quat="0.974362279 -0.108347998 0.197177231 0">
        <joint name="leg6_u1" class="universal" axis="1 0 0"/>
        <joint name="leg6_u2" class="universal" axis="0 1 0"/>
        <geom name="leg6_housing" class="leg_housing"/>
        <body name="leg6_rod">
          <joint name="leg6_slide" class="leg_slide"/>
          <geom name="leg6_rod" class="leg_rod" pos="0 0 0.812639505"/>
          <site name="leg6_top" pos="0 0 1.1126395"/>
        </body>
      </body>
    </body>
    <!-- `platform`: plane of the ball-joint centres; free, held only by the six legs. -->
    <body name="platform" pos="0 0 1" childclass="hexapod">
      <freejoint name="platform_free"/>
      <geom name="platform_plate" type="cylinder" size="0.56 0.02" pos="0 0 0.04" mass="100"/>
      <site name="platform_anchor1" pos="0.321393805 -0.383022222 0"/>
      <site name="platform_anchor2" pos="0.321393805 0.383022222 0"/>
      <site name="platform_anchor3" pos="0.171010072 0.46984631 0"/>
      <site name="platform_anchor4" pos="-0.492403877 0.0868240888 0"/>
      <site name="platform_anchor5" pos="-0.492403877 -0.0868240888 0"/>
      <site name="platform_anchor6" pos="0.171010072 -0.46984631 0"/>
      <!-- The part's mounting face, 60 mm above the ball-joint plane (twin.cell.layout). -->
      <site name="part_mount" pos="0 0 0.06"/>
    </body>
  </worldbody>

  <equality>
    <connect class="hexapod" name="leg1_ball" site1="leg1_top" site2="platform_anchor1"/>
    <connect class="hexapod" name="leg2_ball" site1="leg2_top" site2="platform_anchor2"/>
    <connect class="hexapod" name="leg3_ball" site1="leg3_top" site2="platform_anchor3"/>
    <connect class="hexapod" name="leg4_ball" site1="leg4_top" site2="platform_anchor4"/>
    <connect class="hexapod" name="leg5_ball" site1="leg5_top" site2="platform_anchor5"/>
    <connect class="hexapod" name="leg6_ball" site1="leg6_top" site2="platform_anchor6"/>
  </equality>

  <actuator>
    <pid name="leg1" class="leg_servo" joint="leg1_slide"/>
    <pid name="leg2" class="leg_servo" joint="leg2_slide"/>
    <pid name="leg3" class="leg_servo" joint="leg3_slide"/>
    <pid name="leg4" class="leg_servo" joint="leg4_slide"/>
    <pid name="leg5" class="leg_servo" joint="leg5_slide"/>
    <pid name="leg6" class="leg_servo" joint="leg6_slide"/>
  </actuator>

  <sensor>
    <jointpos name="leg1_encoder" joint="leg1_slide"/>
    <jointpos name="leg2_encoder" joint="leg2_slide"/>
    <jointpos name="leg3_encoder" joint="leg3_slide"/>
    <jointpos name="leg4_encoder" joint="leg4_slide"/>
    <jointpos name="leg5_encoder" joint="leg5_slide"/>
    <jointpos name="leg6_encoder" joint="leg6_slide"/>
  </sensor>
</mujoco>
