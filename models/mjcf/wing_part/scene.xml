<!-- The wing part alone, fixed in space, for inspection. -->
<mujoco model="wing_part scene">
  <include file="wing_part.xml"/>
  <option timestep="0.001"/>
  <visual><global offwidth="1280" offheight="960"/></visual>
  <worldbody>
    <light name="key" pos="0 -4 6" dir="0 0.5 -1"/>
    <geom name="floor" type="plane" size="4 3 0.05" rgba="0.8 0.8 0.8 1"/>
  </worldbody>
</mujoco>
