<?xml version="1.0"?>
<!DOCTYPE mujoco [<!ENTITY len "1">]>
<mujoco><worldbody><body name="a"><joint name="j"/><geom size="0.1"/><body name="b" pos="&len; 0 0"/></body></worldbody></mujoco>
