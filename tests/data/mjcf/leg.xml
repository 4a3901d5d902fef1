<!-- A 6-joint leg (twin: leg.urdf): body frames as euler angles in degrees with the z-y-x
     sequence, zaxis at the ankle; joint axes from <default> classes (included), childclass on
     the thigh; two joints in the hip body and two in the ankle body; the foot inside a <frame>. -->
<mujoco model="leg">
  <compiler angle="degree" eulerseq="zyx"/>
  <include file="leg_defaults.xml"/>
  <worldbody>
    <body name="pelvis">
      <geom/>
      <body name="hip" pos="0 0.1 -0.05" euler="10 0 5">
        <joint name="hip_yaw" class="yaw"/>
        <joint name="hip_roll" class="roll" pos="0 0 -0.03"/>
        <geom/>
        <body name="thigh" pos="0 0 -0.06" euler="0 -8 0" childclass="pitch">
          <joint name="hip_pitch"/>
          <geom/>
          <body name="shin" pos="0.01 0 -0.4">
            <joint name="knee" range="0 150"/>
            <geom/>
            <frame pos="0 0 -0.38" euler="3 0 0">
              <body name="ankle" pos="0 0.005 0" zaxis="0.1 0.05 1">
                <joint name="ankle_pitch"/>
                <joint name="ankle_roll" class="roll"/>
                <geom/>
                <body name="foot" pos="0.03 0 -0.05"/>
              </body>
            </frame>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
</mujoco>
