<!-- Two <worldbody> elements: MuJoCo merges them. The first holds a floor and a table, the second
     the arm; several top-level bodies, so the default chain starts at the world. -->
<mujoco model="two_worldbodies">
  <worldbody>
    <geom name="floor" type="plane" size="1 1 0.1"/>
    <body name="table" pos="0.5 0 0.3">
      <geom type="box" size="0.3 0.3 0.02"/>
    </body>
  </worldbody>
  <worldbody>
    <body name="base" pos="0 0.2 0.1" euler="0 0 -20">
      <geom size="0.05"/>
      <body name="l1" pos="0 0 0.1">
        <joint name="j1" axis="0 0 1"/>
        <geom size="0.03"/>
        <body name="l2" pos="0 0 0.2">
          <joint name="j2" axis="0 1 0"/>
          <geom size="0.03"/>
          <body name="l3" pos="0.3 0 0">
            <joint name="j3" type="slide" axis="1 0 0" range="-0.1 0.1"/>
            <geom size="0.03"/>
            <body name="tool" pos="0.1 0 0"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
</mujoco>
