<mujoco><worldbody><body name="a"><joint name="j"/><body name="a" pos="1 0 0"/></body></worldbody></mujoco>
