<!-- <replicate>: four fingers around a hub, each copy turned 90 degrees and raised 5 cm from the last;
     MuJoCo names the copies finger0..finger3 (their joints lift0.., curl0..). The chain to tip2 is the
     third copy's. -->
<mujoco model="replicate">
  <worldbody>
    <body name="hub" pos="0 0 0.5">
      <joint name="spin" axis="0 0 1"/>
      <geom size="0.05"/>
      <replicate count="4" euler="0 0 90" offset="0 0 0.05">
        <body name="finger" pos="0.2 0 0">
          <joint name="lift" axis="0 1 0"/>
          <geom size="0.03"/>
          <body name="phalanx" pos="0.15 0 0" euler="0 0 10">
            <joint name="curl" axis="0 1 0"/>
            <geom size="0.02"/>
            <body name="tip" pos="0.1 0 0"/>
          </body>
        </body>
      </replicate>
    </body>
  </worldbody>
</mujoco>
