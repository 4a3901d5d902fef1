<?xml version="1.0"?>
<!DOCTYPE r [<!ENTITY s SYSTEM "../../secret_for_xxe.txt">]>
<robot xmlns:xacro="http://www.ros.org/wiki/xacro"><link name="&s;"/></robot>
