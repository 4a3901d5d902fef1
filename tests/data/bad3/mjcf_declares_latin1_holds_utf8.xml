<?xml version="1.0" encoding="ISO-8859-1"?>
<!-- SCARA kinematics (the twin of robots/scara.urdf): the quill frame as xyaxes (z down), the
     quill a slide joint; the links carry mesh geoms whose files are not shipped (kinematics
     never needs them). Ranges in degrees for hinges, metres for the slide. -->
<mujoco model="rôbotscara">
  <asset>
    <mesh name="link_mesh" file="meshes/scara_link.stl"/>
  </asset>
  <worldbody>
    <body name="base_link">
      <geom type="mesh" mesh="link_mesh"/>
      <body name="link1" pos="0 0 0.3">
        <joint name="joint1" range="-105 105"/>
        <geom type="mesh" mesh="link_mesh"/>
        <body name="link2" pos="0.3 0.125 0.02">
          <joint name="joint2" range="-157.5 157.5"/>
          <geom type="mesh" mesh="link_mesh"/>
          <body name="link3" pos="0.264 -0.077 0" xyaxes="1 0 0 0 -1 0">
            <joint name="joint3" type="slide" axis="0 0 1" range="0 0.21"/>
            <geom type="sphere" size="0.02"/>
            <body name="link4" pos="0 0 0.18" zaxis="0 0 1">
              <joint name="joint4" range="-360 360"/>
              <geom type="sphere" size="0.02"/>
              <body name="tool0" pos="0 0 0.02"/>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
</mujoco>
