<?xml version="1.0"?>
<package format="3">
  <name>demo_description</name>
  <version>0.0.1</version>
  <description>A three-joint arm written the way ROS description packages write xacro.</description>
  <maintainer email="nobody@example.com">nobody</maintainer>
  <license>BSD</license>
</package>
