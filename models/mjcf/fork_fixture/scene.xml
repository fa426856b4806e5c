<!-- The fork fixture alone, for inspection (the fixture frame sits 1.56 m up, as docked). -->
<mujoco model="fork_fixture scene">
  <include file="fork_fixture.xml"/>
  <option timestep="0.001"/>
  <visual><global offwidth="2588" offheight="1940"/></visual>
  <worldbody>
    <light name="key" pos="-1 -3 5" dir="0 0.5 -1"/>
    <geom name="floor" type="plane" size="4 3 0.05" pos="0 0 -1.56" rgba="0.8 0.8 0.8 1"/>
  </worldbody>
</mujoco>
