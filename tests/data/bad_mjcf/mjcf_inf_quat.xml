<mujoco><worldbody><body name="a" quat="1 0 inf 0"><joint name="j"/><body name="b" pos="1 0 0"/></body></worldbody></mujoco>
