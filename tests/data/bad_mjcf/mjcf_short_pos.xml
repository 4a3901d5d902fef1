<mujoco><worldbody><body name="a" pos="1 2"><joint name="j"/><body name="b" pos="1 0 0"/></body></worldbody></mujoco>
