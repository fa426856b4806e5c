<!-- One iGPS transmitter on its mast. Body origin: the rotor centre (the point the angle
     measurements refer to); x is the transmitter's azimuth zero, z up. The mast reaches the
     floor 4 m below by default; the cell builder sets its length from the scenario. -->
<mujoco model="igps_transmitter">
  <default>
    <default class="transmitter">
      <geom contype="0" conaffinity="0" group="2" rgba="0.15 0.15 0.18 1"/>
      <site group="4" size="0.02"/>
    </default>
  </default>
  <worldbody>
    <body name="transmitter" childclass="transmitter">
      <geom name="head" type="cylinder" size="0.09 0.12" rgba="0.9 0.3 0.1 1"/>
      <geom name="mast" type="cylinder" size="0.025 1.94" pos="0 0 -2.06"/>
      <site name="rotor"/>
    </body>
  </worldbody>
</mujoco>
