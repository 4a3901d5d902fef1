<!-- The arm that attach.xml attaches; its include resolves against this folder. -->
<mujoco model="arm">
  <include file="arm_classes.xml"/>
  <worldbody>
    <body name="arm_base">
      <geom size="0.03"/>
      <body name="upper" pos="0 0 0.1">
        <joint name="shoulder" class="pitch"/>
        <geom size="0.03"/>
        <body name="fore" pos="0.3 0 0">
          <joint name="elbow" class="pitch" ref="20"/>
          <geom size="0.03"/>
          <body name="hand" pos="0.25 0 0">
            <joint name="wrist" class="roll"/>
            <geom size="0.02"/>
            <body name="tool" pos="0.05 0 0.01"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
</mujoco>
