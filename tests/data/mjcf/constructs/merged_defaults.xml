<!-- Two top-level <default> blocks: MuJoCo merges them into its one main class (the first gives every
     joint its axis and range, the second adds the class "yaw"). -->
<mujoco model="merged_defaults">
  <default>
    <joint axis="0 1 0" range="-90 90"/>
    <geom size="0.02"/>
  </default>
  <default>
    <default class="yaw">
      <joint axis="0 0 1"/>
    </default>
  </default>
  <worldbody>
    <body name="base">
      <geom/>
      <body name="l1" pos="0 0 0.3">
        <joint name="j1" class="yaw"/>
        <geom/>
        <body name="l2" pos="0 0.1 0.2" euler="0 20 0">
          <joint name="j2"/>
          <geom/>
          <body name="l3" pos="0.35 0 0">
            <joint name="j3"/>
            <geom/>
            <body name="tool" pos="0.2 0 0.05"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
</mujoco>
