<!-- The inspection AGV and gantry alone, for inspection. -->
<mujoco model="agv_gantry scene">
  <include file="agv_gantry.xml"/>
  <option timestep="0.001" integrator="implicitfast"/>
  <visual><global offwidth="1280" offheight="960"/></visual>
  <worldbody>
    <light name="key" pos="2 -3 5" dir="-0.3 0.5 -1"/>
    <geom name="floor" type="plane" size="4 3 0.05" rgba="0.8 0.8 0.8 1"/>
  </worldbody>
</mujoco>
