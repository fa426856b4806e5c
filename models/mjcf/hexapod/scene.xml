<!-- The hexapod alone, unloaded, for inspection: `python -m mujoco.viewer` or `twin snapshot`. -->
<mujoco model="hexapod scene">
  <include file="hexapod.xml"/>
  <option timestep="0.001" integrator="implicitfast"/>
  <visual><global offwidth="1280" offheight="960"/></visual>
  <worldbody>
    <light name="key" pos="2 -2 4" dir="-0.5 0.5 -1"/>
    <geom name="floor" type="plane" size="3 3 0.05" pos="0 0 -0.5" rgba="0.8 0.8 0.8 1"/>
  </worldbody>
</mujoco>
