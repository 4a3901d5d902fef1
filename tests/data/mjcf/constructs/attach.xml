<!-- <attach>: an arm model (parts/arm.xml, which includes its own classes from parts/) attached with
     a prefix inside a <frame> of a turret body; the chain is the turret's joint and the arm's three. -->
<mujoco model="attach">
  <asset>
    <model name="arm" file="parts/arm.xml"/>
  </asset>
  <worldbody>
    <body name="mount" pos="0 0 0.4" euler="0 0 30">
      <joint name="turret" axis="0 0 1"/>
      <geom size="0.05"/>
      <frame pos="0.1 0 0.05" euler="0 -15 0">
        <attach model="arm" body="arm_base" prefix="left_"/>
      </frame>
    </body>
  </worldbody>
</mujoco>
