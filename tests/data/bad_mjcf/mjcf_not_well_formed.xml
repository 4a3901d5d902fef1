<mujoco><worldbody><body name="a"><joint name="j"/><body name="b" pos="1 0 0"></worldbody></mujoco>
