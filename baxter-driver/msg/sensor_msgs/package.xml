<?xml version="1.0"?>
<package format="2">
  <name>sensor_msgs</name>
  <version>0.0.0</version>
  <description>The sensor_msgs messages baxter-driver uses, written from their published field lists.</description>
  <maintainer email="dev@baxter-grasp.invalid">baxter-grasp developers</maintainer>
  <license>MIT OR Apache-2.0</license>
  <buildtool_depend>catkin</buildtool_depend>
</package>
