<mujoco><worldbody><body name="a"><joint type="ball"/><body name="b"><joint name="j"/></body></body></worldbody></mujoco>
