<mujoco><include file="../secret_for_xxe.txt"/><worldbody><body name="a"><joint name="j"/><geom size="0.1"/><body name="b" pos="1 0 0"/></body></worldbody></mujoco>
