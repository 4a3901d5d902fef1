<?xml version="1.0"?>
<!DOCTYPE mujoco [<!ENTITY secret SYSTEM "../../secret_for_xxe.txt">]>
<mujoco><default><joint axis="&secret;"/></default></mujoco>
