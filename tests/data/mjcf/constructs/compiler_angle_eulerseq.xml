<!-- <compiler angle="radian" eulerseq="ZYX">: euler angles in radians about the fixed axes (upper case),
     joint ranges and refs in radians; one body each with axisangle, xyaxes and zaxis. -->
<mujoco model="angles">
  <compiler angle="radian" eulerseq="ZYX"/>
  <default>
    <geom size="0.03"/>
  </default>
  <worldbody>
    <body name="b1" pos="0 0 0.2" euler="0.3 -0.2 0.5">
      <joint name="j1" axis="0 0 1" range="-2 2" ref="0.4"/>
      <geom/>
      <body name="b2" pos="0.1 0 0.1" axisangle="1 1 0 1.2">
        <joint name="j2" axis="0 1 0" range="-1.5 1.5"/>
        <geom/>
        <body name="b3" pos="0.3 0 0" xyaxes="0 1 0 -1 0 0.2">
          <joint name="j3" type="slide" axis="1 0 0" range="-0.1 0.2" ref="0.05"/>
          <geom/>
          <body name="b4" pos="0 0 0.2" zaxis="0.2 0.3 1">
            <joint name="j4" axis="1 0 0"/>
            <geom/>
            <body name="tool" pos="0.1 0 0" euler="1.0 0.5 -0.25"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
</mujoco>
