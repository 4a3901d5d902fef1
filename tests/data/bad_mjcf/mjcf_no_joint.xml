<mujoco><worldbody><body name="a"><geom size="1"/><body name="b" pos="1 0 0"/></body></worldbody></mujoco>
