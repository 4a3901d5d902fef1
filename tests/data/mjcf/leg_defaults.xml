<!-- Joint classes of leg.xml: every joint is limited, the leg classes set the axes. -->
<mujoco>
  <default>
    <joint range="-90 90" limited="true"/>
    <geom type="capsule" size="0.02" fromto="0 0 0 0 0 -0.1"/>
    <default class="leg">
      <joint damping="1"/>
      <default class="yaw">
        <joint axis="0 0 1" range="-45 45"/>
      </default>
      <default class="roll">
        <joint axis="1 0 0"/>
      </default>
      <default class="pitch">
        <joint axis="0 1 0"/>
      </default>
    </default>
  </default>
</mujoco>
