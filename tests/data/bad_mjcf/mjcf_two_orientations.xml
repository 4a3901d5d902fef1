<mujoco><worldbody><body name="a" euler="0 0 0" quat="1 0 0 0"><joint name="j"/><body name="b" pos="1 0 0"/></body></worldbody></mujoco>
