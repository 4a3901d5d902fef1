<mujoco><worldbody><body name="a"><joint name="j" class="nope"/><body name="b" pos="1 0 0"/></body></worldbody></mujoco>
