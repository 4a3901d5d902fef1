<!-- Franka Panda kinematics (the twin of robots/panda.urdf, modified D-H frames): body frames as
     euler (intrinsic x-y-z, radians) and axisangle; joint 4 written at its reference pose
     ref = -1.5 rad, so its body is turned by -1.5 rad about its z axis. -->
<mujoco model="panda">
  <compiler angle="radian"/>
  <worldbody>
    <body name="panda_link0">
      <body name="panda_link1" pos="0 0 0.333">
        <joint name="panda_joint1" range="-2.8973 2.8973"/>
        <body name="panda_link2" euler="-1.5707963267948966 0 0">
          <joint name="panda_joint2" range="-1.7628 1.7628"/>
          <body name="panda_link3" pos="0 -0.316 0" axisangle="1 0 0 1.5707963267948966">
            <joint name="panda_joint3" range="-2.8973 2.8973"/>
            <body name="panda_link4" pos="0.0825 0 0" euler="1.5707963267948966 0 -1.5">
              <joint name="panda_joint4" range="-3.0718 -0.0698" ref="-1.5"/>
              <body name="panda_link5" pos="-0.0825 0.384 0" axisangle="-1 0 0 1.5707963267948966">
                <joint name="panda_joint5" range="-2.8973 2.8973"/>
                <body name="panda_link6" euler="1.5707963267948966 0 0">
                  <joint name="panda_joint6" range="-0.0175 3.7525"/>
                  <body name="panda_link7" pos="0.088 0 0" euler="1.5707963267948966 0 0">
                    <joint name="panda_joint7" range="-2.8973 2.8973"/>
                    <body name="panda_link8" pos="0 0 0.107"/>
                  </body>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
</mujoco>
