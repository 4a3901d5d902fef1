<mujoco><worldbody><body name="a"><joint name="j" limited="true"/><body name="b" pos="1 0 0"/></body></worldbody></mujoco>
