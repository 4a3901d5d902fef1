<mujoco><include file="include/entity.xml"/><worldbody><body name="a"><joint name="j"/><geom size="0.1"/><body name="b" pos="1 0 0"/></body></worldbody></mujoco>
