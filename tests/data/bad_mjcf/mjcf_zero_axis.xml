<mujoco><worldbody><body name="a"><joint name="j" axis="0 0 0"/><body name="b" pos="1 0 0"/></body></worldbody></mujoco>
