<?xml version="1.0"?>
<!-- Baxter's two 7-joint arms, written for the baxter-driver crate from Rethink Robotics'
     published kinematic facts (joint origins, axes, position/velocity/effort limits, gripper
     and hand-camera mounts). Collision geometry is primitives only: cylinders that the crate
     turns into capsules, plus a torso cylinder of this project's own (the published torso
     collision shape is a mesh). Frames and units follow URDF: metres, radians. -->
<robot name="baxter">
  <link name="base"/>
  <joint name="torso_t0" type="fixed">
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <parent link="base"/>
    <child link="torso"/>
  </joint>
  <link name="torso">
    <collision>
      <origin xyz="-0.06 0 0.25" rpy="0 0 0"/>
      <geometry><cylinder radius="0.13" length="0.60"/></geometry>
    </collision>
  </link>
  <!-- left arm -->
  <joint name="left_torso_arm_mount" type="fixed">
    <origin xyz="0.024645 0.219645 0.118588" rpy="0 0 0.7854"/>
    <parent link="torso"/>
    <child link="left_arm_mount"/>
  </joint>
  <link name="left_arm_mount"/>
  <joint name="left_s0" type="revolute">
    <origin xyz="0.055695 0 0.011038" rpy="0 0 0"/>
    <parent link="left_arm_mount"/>
    <child link="left_upper_shoulder"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.70167993878" upper="1.70167993878" effort="50.0" velocity="1.5"/>
  </joint>
  <link name="left_upper_shoulder">
    <collision>
      <origin xyz="0 0 0.1361" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.2722"/></geometry>
    </collision>
  </link>
  <joint name="left_s1" type="revolute">
    <origin xyz="0.069 0 0.27035" rpy="-1.57079632679 0 0"/>
    <parent link="left_upper_shoulder"/>
    <child link="left_lower_shoulder"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.147" upper="1.047" effort="100.0" velocity="1.5"/>
  </joint>
  <link name="left_lower_shoulder">
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.12"/></geometry>
    </collision>
  </link>
  <joint name="left_e0" type="revolute">
    <origin xyz="0.102 0 0" rpy="1.57079632679 0 1.57079632679"/>
    <parent link="left_lower_shoulder"/>
    <child link="left_upper_elbow"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.05417993878" upper="3.05417993878" effort="50.0" velocity="1.5"/>
  </joint>
  <link name="left_upper_elbow">
    <collision>
      <origin xyz="0 0 -0.0535" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.107"/></geometry>
    </collision>
  </link>
  <joint name="left_e0_fixed" type="fixed">
    <origin xyz="0.107 0 0" rpy="1.57079632679 0 1.57079632679"/>
    <parent link="left_lower_shoulder"/>
    <child link="left_upper_elbow_visual"/>
  </joint>
  <link name="left_upper_elbow_visual">
    <collision>
      <origin xyz="0 0 0.1365" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.273"/></geometry>
    </collision>
  </link>
  <joint name="left_e1" type="revolute">
    <origin xyz="0.069 0 0.26242" rpy="-1.57079632679 -1.57079632679 0"/>
    <parent link="left_upper_elbow"/>
    <child link="left_lower_elbow"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.05" upper="2.618" effort="50.0" velocity="1.5"/>
  </joint>
  <link name="left_lower_elbow">
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.10"/></geometry>
    </collision>
  </link>
  <joint name="left_w0" type="revolute">
    <origin xyz="0.10359 0 0" rpy="1.57079632679 0 1.57079632679"/>
    <parent link="left_lower_elbow"/>
    <child link="left_upper_forearm"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.059" upper="3.059" effort="15.0" velocity="4.0"/>
  </joint>
  <link name="left_upper_forearm">
    <collision>
      <origin xyz="0 0 -0.044" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.088"/></geometry>
    </collision>
  </link>
  <joint name="left_w0_fixed" type="fixed">
    <origin xyz="0.088 0 0" rpy="1.57079632679 0 1.57079632679"/>
    <parent link="left_lower_elbow"/>
    <child link="left_upper_forearm_visual"/>
  </joint>
  <link name="left_upper_forearm_visual">
    <collision>
      <origin xyz="0 0 0.136" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.272"/></geometry>
    </collision>
  </link>
  <joint name="left_w1" type="revolute">
    <origin xyz="0.01 0 0.2707" rpy="-1.57079632679 -1.57079632679 0"/>
    <parent link="left_upper_forearm"/>
    <child link="left_lower_forearm"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.57079632679" upper="2.094" effort="15.0" velocity="4.0"/>
  </joint>
  <link name="left_lower_forearm">
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.10"/></geometry>
    </collision>
  </link>
  <joint name="left_w2" type="revolute">
    <origin xyz="0.115975 0 0" rpy="1.57079632679 0 1.57079632679"/>
    <parent link="left_lower_forearm"/>
    <child link="left_wrist"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.059" upper="3.059" effort="15.0" velocity="4.0"/>
  </joint>
  <link name="left_wrist">
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.165"/></geometry>
    </collision>
  </link>
  <joint name="left_hand" type="fixed">
    <origin xyz="0 0 0.11355" rpy="0 0 0"/>
    <parent link="left_wrist"/>
    <child link="left_hand"/>
  </joint>
  <link name="left_hand">
    <collision>
      <origin xyz="0 0 -0.0232" rpy="0 0 0"/>
      <geometry><cylinder radius="0.04" length="0.0464"/></geometry>
    </collision>
  </link>
  <joint name="left_hand_camera" type="fixed">
    <origin xyz="0.03825 0.012 0.015355" rpy="0 0 -1.57079633"/>
    <parent link="left_hand"/>
    <child link="left_hand_camera"/>
  </joint>
  <link name="left_hand_camera"/>
  <joint name="left_gripper_base" type="fixed">
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <parent link="left_hand"/>
    <child link="left_gripper_base"/>
  </joint>
  <link name="left_gripper_base"/>
  <joint name="left_endpoint" type="fixed">
    <origin xyz="0 0 0.025" rpy="0 0 0"/>
    <parent link="left_gripper_base"/>
    <child link="left_gripper"/>
  </joint>
  <link name="left_gripper">
    <collision>
      <origin xyz="0 0 -0.0125" rpy="0 0 0"/>
      <geometry><cylinder radius="0.015" length="0.025"/></geometry>
    </collision>
  </link>
  <!-- right arm -->
  <joint name="right_torso_arm_mount" type="fixed">
    <origin xyz="0.024645 -0.219645 0.118588" rpy="0 0 -0.7854"/>
    <parent link="torso"/>
    <child link="right_arm_mount"/>
  </joint>
  <link name="right_arm_mount"/>
  <joint name="right_s0" type="revolute">
    <origin xyz="0.055695 0 0.011038" rpy="0 0 0"/>
    <parent link="right_arm_mount"/>
    <child link="right_upper_shoulder"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.70167993878" upper="1.70167993878" effort="50.0" velocity="1.5"/>
  </joint>
  <link name="right_upper_shoulder">
    <collision>
      <origin xyz="0 0 0.1361" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.2722"/></geometry>
    </collision>
  </link>
  <joint name="right_s1" type="revolute">
    <origin xyz="0.069 0 0.27035" rpy="-1.57079632679 0 0"/>
    <parent link="right_upper_shoulder"/>
    <child link="right_lower_shoulder"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.147" upper="1.047" effort="100.0" velocity="1.5"/>
  </joint>
  <link name="right_lower_shoulder">
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.12"/></geometry>
    </collision>
  </link>
  <joint name="right_e0" type="revolute">
    <origin xyz="0.102 0 0" rpy="1.57079632679 0 1.57079632679"/>
    <parent link="right_lower_shoulder"/>
    <child link="right_upper_elbow"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.05417993878" upper="3.05417993878" effort="50.0" velocity="1.5"/>
  </joint>
  <link name="right_upper_elbow">
    <collision>
      <origin xyz="0 0 -0.0535" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.107"/></geometry>
    </collision>
  </link>
  <joint name="right_e0_fixed" type="fixed">
    <origin xyz="0.107 0 0" rpy="1.57079632679 0 1.57079632679"/>
    <parent link="right_lower_shoulder"/>
    <child link="right_upper_elbow_visual"/>
  </joint>
  <link name="right_upper_elbow_visual">
    <collision>
      <origin xyz="0 0 0.1365" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.273"/></geometry>
    </collision>
  </link>
  <joint name="right_e1" type="revolute">
    <origin xyz="0.069 0 0.26242" rpy="-1.57079632679 -1.57079632679 0"/>
    <parent link="right_upper_elbow"/>
    <child link="right_lower_elbow"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.05" upper="2.618" effort="50.0" velocity="1.5"/>
  </joint>
  <link name="right_lower_elbow">
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.10"/></geometry>
    </collision>
  </link>
  <joint name="right_w0" type="revolute">
    <origin xyz="0.10359 0 0" rpy="1.57079632679 0 1.57079632679"/>
    <parent link="right_lower_elbow"/>
    <child link="right_upper_forearm"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.059" upper="3.059" effort="15.0" velocity="4.0"/>
  </joint>
  <link name="right_upper_forearm">
    <collision>
      <origin xyz="0 0 -0.044" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.088"/></geometry>
    </collision>
  </link>
  <joint name="right_w0_fixed" type="fixed">
    <origin xyz="0.088 0 0" rpy="1.57079632679 0 1.57079632679"/>
    <parent link="right_lower_elbow"/>
    <child link="right_upper_forearm_visual"/>
  </joint>
  <link name="right_upper_forearm_visual">
    <collision>
      <origin xyz="0 0 0.136" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.272"/></geometry>
    </collision>
  </link>
  <joint name="right_w1" type="revolute">
    <origin xyz="0.01 0 0.2707" rpy="-1.57079632679 -1.57079632679 0"/>
    <parent link="right_upper_forearm"/>
    <child link="right_lower_forearm"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.57079632679" upper="2.094" effort="15.0" velocity="4.0"/>
  </joint>
  <link name="right_lower_forearm">
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.10"/></geometry>
    </collision>
  </link>
  <joint name="right_w2" type="revolute">
    <origin xyz="0.115975 0 0" rpy="1.57079632679 0 1.57079632679"/>
    <parent link="right_lower_forearm"/>
    <child link="right_wrist"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.059" upper="3.059" effort="15.0" velocity="4.0"/>
  </joint>
  <link name="right_wrist">
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.165"/></geometry>
    </collision>
  </link>
  <joint name="right_hand" type="fixed">
    <origin xyz="0 0 0.11355" rpy="0 0 0"/>
    <parent link="right_wrist"/>
    <child link="right_hand"/>
  </joint>
  <link name="right_hand">
    <collision>
      <origin xyz="0 0 -0.0232" rpy="0 0 0"/>
      <geometry><cylinder radius="0.04" length="0.0464"/></geometry>
    </collision>
  </link>
  <joint name="right_hand_camera" type="fixed">
    <origin xyz="0.03825 0.012 0.015355" rpy="0 0 -1.57079633"/>
    <parent link="right_hand"/>
    <child link="right_hand_camera"/>
  </joint>
  <link name="right_hand_camera"/>
  <joint name="right_gripper_base" type="fixed">
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <parent link="right_hand"/>
    <child link="right_gripper_base"/>
  </joint>
  <link name="right_gripper_base"/>
  <joint name="right_endpoint" type="fixed">
    <origin xyz="0 0 0.025" rpy="0 0 0"/>
    <parent link="right_gripper_base"/>
    <child link="right_gripper"/>
  </joint>
  <link name="right_gripper">
    <collision>
      <origin xyz="0 0 -0.0125" rpy="0 0 0"/>
      <geometry><cylinder radius="0.015" length="0.025"/></geometry>
    </collision>
  </link>
</robot>
