<?xml version="1.0"?>
<package format="2">
  <name>geometry_msgs</name>
  <version>0.0.0</version>
  <description>The geometry_msgs messages baxter-driver uses, written from their published field lists.</description>
  <maintainer email="dev@baxter-grasp.invalid">baxter-grasp developers</maintainer>
  <license>MIT OR Apache-2.0</license>
  <buildtool_depend>catkin</buildtool_depend>
</package>
