<mujoco><include file="include/no_such_file.xml"/><worldbody><body name="a"><joint name="j"/><geom size="0.1"/><body name="b" pos="1 0 0"/></body></worldbody></mujoco>
