<!-- <frame>s with childclass: nested frames carry the bodies' poses, a frame's childclass gives the
     joints inside it their axis and range, and a joint sits inside a frame of its body. -->
<mujoco model="frames">
  <compiler angle="degree"/>
  <default>
    <joint axis="0 0 1"/>
    <geom size="0.03"/>
    <default class="bend">
      <joint axis="0 1 0" range="-120 120"/>
    </default>
  </default>
  <worldbody>
    <body name="base">
      <joint name="yaw"/>
      <geom/>
      <frame pos="0 0 0.2" euler="0 0 45" childclass="bend">
        <frame pos="0.05 0 0" euler="30 0 0">
          <body name="upper">
            <joint name="shoulder"/>
            <geom/>
            <body name="lower" pos="0.3 0 0">
              <joint name="elbow" pos="0 0 0.01"/>
              <geom/>
              <frame pos="0.2 0 0" euler="90 0 0">
                <joint name="twist" axis="0 0 1" range="-90 90"/>
              </frame>
              <frame euler="0 0 -45">
                <body name="tool" pos="0.25 0 0"/>
              </frame>
            </body>
          </body>
        </frame>
      </frame>
    </body>
  </worldbody>
</mujoco>
