<?xml version="1.0"?>
<!DOCTYPE mujoco [<!ENTITY secret SYSTEM "../secret_for_xxe.txt">]>
<mujoco model="&secret;"><worldbody><body name="a"><joint name="j"/><geom size="0.1"/><body name="b" pos="1 0 0"/></body></worldbody></mujoco>
