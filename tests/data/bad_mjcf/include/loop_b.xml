<mujoco><include file="mjcf_include_mutual.xml"/></mujoco>
