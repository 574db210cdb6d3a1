<?xml version="1.0"?>
<!-- A standing operator's arms: seven joints each (shoulder flexion, abduction and rotation,
     elbow flexion, forearm rotation, wrist flexion and deviation), segment lengths and joint
     ranges of a median adult (upper arm 0.30 m, forearm 0.26 m, palm 0.08 m, shoulders 1.40 m
     above the floor and 0.38 m apart). The root, torso, stands on the floor between the feet,
     facing +x. Each hand's z axis points out of the palm, the way a hand approaches a part;
     the right arm comes first. -->
<robot name="human-arm">
  <link name="torso"/>
  <link name="right_upper_arm_0"/>
  <link name="right_upper_arm_1"/>
  <link name="right_upper_arm"/>
  <link name="right_forearm_0"/>
  <link name="right_forearm"/>
  <link name="right_wrist"/>
  <link name="right_palm"/>
  <link name="right_hand"/>
  <joint name="right_shoulder_flexion" type="revolute">
    <parent link="torso"/><child link="right_upper_arm_0"/>
    <origin xyz="0 -0.19 1.40" rpy="0 0 0"/><axis xyz="0 -1 0"/>
    <limit lower="-0.87" upper="3.10"/>
  </joint>
  <joint name="right_shoulder_abduction" type="revolute">
    <parent link="right_upper_arm_0"/><child link="right_upper_arm_1"/>
    <axis xyz="-1 0 0"/>
    <limit lower="-0.52" upper="2.97"/>
  </joint>
  <joint name="right_shoulder_rotation" type="revolute">
    <parent link="right_upper_arm_1"/><child link="right_upper_arm"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.22" upper="1.57"/>
  </joint>
  <joint name="right_elbow_flexion" type="revolute">
    <parent link="right_upper_arm"/><child link="right_forearm_0"/>
    <origin xyz="0 0 -0.30" rpy="0 0 0"/><axis xyz="0 -1 0"/>
    <limit lower="0" upper="2.62"/>
  </joint>
  <joint name="right_forearm_rotation" type="revolute">
    <parent link="right_forearm_0"/><child link="right_forearm"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.40" upper="1.40"/>
  </joint>
  <joint name="right_wrist_flexion" type="revolute">
    <parent link="right_forearm"/><child link="right_wrist"/>
    <origin xyz="0 0 -0.26" rpy="0 0 0"/><axis xyz="0 -1 0"/>
    <limit lower="-1.22" upper="1.22"/>
  </joint>
  <joint name="right_wrist_deviation" type="revolute">
    <parent link="right_wrist"/><child link="right_palm"/>
    <axis xyz="-1 0 0"/>
    <limit lower="-0.52" upper="0.35"/>
  </joint>
  <joint name="right_grip" type="fixed">
    <parent link="right_palm"/><child link="right_hand"/>
    <origin xyz="0 0 -0.08" rpy="3.1415927 0 0"/>
  </joint>
  <link name="left_upper_arm_0"/>
  <link name="left_upper_arm_1"/>
  <link name="left_upper_arm"/>
  <link name="left_forearm_0"/>
  <link name="left_forearm"/>
  <link name="left_wrist"/>
  <link name="left_palm"/>
  <link name="left_hand"/>
  <joint name="left_shoulder_flexion" type="revolute">
    <parent link="torso"/><child link="left_upper_arm_0"/>
    <origin xyz="0 0.19 1.40" rpy="0 0 0"/><axis xyz="0 -1 0"/>
    <limit lower="-0.87" upper="3.10"/>
  </joint>
  <joint name="left_shoulder_abduction" type="revolute">
    <parent link="left_upper_arm_0"/><child link="left_upper_arm_1"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.52" upper="2.97"/>
  </joint>
  <joint name="left_shoulder_rotation" type="revolute">
    <parent link="left_upper_arm_1"/><child link="left_upper_arm"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.22" upper="1.57"/>
  </joint>
  <joint name="left_elbow_flexion" type="revolute">
    <parent link="left_upper_arm"/><child link="left_forearm_0"/>
    <origin xyz="0 0 -0.30" rpy="0 0 0"/><axis xyz="0 -1 0"/>
    <limit lower="0" upper="2.62"/>
  </joint>
  <joint name="left_forearm_rotation" type="revolute">
    <parent link="left_forearm_0"/><child link="left_forearm"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.40" upper="1.40"/>
  </joint>
  <joint name="left_wrist_flexion" type="revolute">
    <parent link="left_forearm"/><child link="left_wrist"/>
    <origin xyz="0 0 -0.26" rpy="0 0 0"/><axis xyz="0 -1 0"/>
    <limit lower="-1.22" upper="1.22"/>
  </joint>
  <joint name="left_wrist_deviation" type="revolute">
    <parent link="left_wrist"/><child link="left_palm"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.52" upper="0.35"/>
  </joint>
  <joint name="left_grip" type="fixed">
    <parent link="left_palm"/><child link="left_hand"/>
    <origin xyz="0 0 -0.08" rpy="3.1415927 0 0"/>
  </joint>
</robot>
