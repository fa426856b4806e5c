<!-- The inspected product on its tooling fixture (gantry paper): an aileron skin whose TRUE
     (manufactured) upper surface is a height field, so the SMR touches the real curved
     surface — MuJoCo collides a mesh by its convex hull, a height field by its triangles.
     Frame `aileron`: root leading-edge corner on the fixture top, x span, y chord, z up.
     twin/cell/inspection.py writes the height field from the scenario's nominal shape and
     deviation field, and sizes the fixture. Derivations: README.md. -->
<mujoco model="aileron">
  <compiler angle="radian" autolimits="true"/>
  <asset>
    <!-- placeholder: size and elevation data come from the scenario -->
    <hfield name="true_surface" size="0.77 0.27 0.05 0.01" nrow="3" ncol="3"
            elevation="0 0 0 0 0 0 0 0 0"/>
    <material name="tooling" rgba="0.45 0.47 0.5 1"/>
    <material name="skin" rgba="0.78 0.8 0.74 1" specular="0.3"/>
  </asset>
  <worldbody>
    <body name="fixture">
      <geom name="fixture_block" type="box" size="0.75 0.25 0.27" pos="0.75 0.25 -0.28"
            contype="0" conaffinity="0" group="2" material="tooling"/>
      <body name="aileron">
        <!-- the only collision geom: class 1 (touches the SMR, conaffinity 8) -->
        <geom name="surface" type="hfield" hfield="true_surface" pos="0.75 0.25 0"
              contype="1" conaffinity="8" condim="1" priority="1" group="2" material="skin"
              solref="0.002 1" solimp="0.99 0.999 1e-5"/>
        <site name="product_origin" size="0.01" group="4"/>
      </body>
    </body>
  </worldbody>
</mujoco>
