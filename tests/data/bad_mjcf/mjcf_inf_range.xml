<mujoco><worldbody><body name="a"><joint name="j" range="-1e999 1"/><body name="b" pos="1 0 0"/></body></worldbody></mujoco>
