<mujoco>
  <default>
    <default class="pitch">
      <joint axis="0 1 0" range="-100 100"/>
    </default>
    <default class="roll">
      <joint axis="1 0 0"/>
    </default>
  </default>
</mujoco>
