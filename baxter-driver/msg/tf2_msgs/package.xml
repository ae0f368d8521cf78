<?xml version="1.0"?>
<package format="2">
  <name>tf2_msgs</name>
  <version>0.0.0</version>
  <description>The tf2_msgs message baxter-driver uses (/tf), written from its published field list.</description>
  <maintainer email="dev@baxter-grasp.invalid">baxter-grasp developers</maintainer>
  <license>MIT OR Apache-2.0</license>
  <buildtool_depend>catkin</buildtool_depend>
  <depend>geometry_msgs</depend>
</package>
