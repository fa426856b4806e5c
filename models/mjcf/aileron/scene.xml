<!-- The aileron on its fixture alone (placeholder surface: flat). -->
<mujoco model="aileron scene">
  <include file="aileron.xml"/>
  <option timestep="0.001" integrator="implicitfast"/>
  <worldbody>
    <light name="key" pos="1 -2 3" dir="-0.2 0.5 -1"/>
    <geom name="floor" type="plane" size="3 3 0.05" pos="0 0 -0.55" rgba="0.8 0.8 0.8 1"/>
  </worldbody>
</mujoco>
