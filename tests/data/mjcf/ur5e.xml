<!-- UR5e kinematics (the twin of robots/ur5e.urdf): body frames as pos + quat (w x y z),
     hinge ranges in degrees (MJCF's default angle unit). -->
<mujoco model="ur5e">
  <default>
    <joint axis="0 0 1" range="-360 360"/>
    <geom type="sphere" size="0.03"/>
  </default>
  <worldbody>
    <body name="base_link">
      <geom/>
      <body name="shoulder_link" pos="0 0 0.1625" quat="0 0 0 1">
        <joint name="shoulder_pan_joint"/>
        <geom/>
        <body name="upper_arm_link" pos="0 0.138 0" quat="0 0 -0.7071067811865476 -0.7071067811865476">
          <joint name="shoulder_lift_joint"/>
          <geom/>
          <body name="forearm_link" pos="-0.425 0 -0.131">
            <joint name="elbow_joint"/>
            <geom/>
            <body name="wrist_1_link" pos="-0.3922 0 0.1263" quat="0.7071067811865476 0 0 0.7071067811865476">
              <joint name="wrist_1_joint"/>
              <geom/>
              <body name="wrist_2_link" pos="-0.0997 0 0" quat="0.5 0.5 -0.5 -0.5">
                <joint name="wrist_2_joint"/>
                <geom/>
                <body name="wrist_3_link" pos="0 0.0996 0" quat="0 0 0.7071067811865476 0.7071067811865476">
                  <joint name="wrist_3_joint"/>
                  <geom/>
                  <body name="tool0" quat="0 0 0 -1"/>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
</mujoco>
