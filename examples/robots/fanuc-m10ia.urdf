<?xml version="1.0"?>
<!-- Fanuc M-10iA, kinematics only: the joint origins, axes, limits and velocities of
     ROS-Industrial fanuc fanuc_m10ia_support/urdf/m10ia_macro.xacro (joints 2 and 3
     antiparallel, joints 3-6 turning about negative axes), and tool0 turned (pi, -pi/2, 0) from
     link_6 as in the later versions of that file, the frame its OPW parameters
     (fanuc_m10ia_support/config/opw_parameters_m10ia.yaml) describe. Collision primitives are
     sized here; link_1 has none, so its capsule falls back to the kinematic segments.
     bezga.Robot.from_urdf(this file) equals Robot.preset("fanuc-m10ia"). -->
<robot name="fanuc-m10ia">
  <link name="base_link"/>
  <link name="link_1"/>
  <link name="link_2">
    <collision>
      <origin xyz="0 0 0.3" rpy="0 0 0"/>
      <geometry><cylinder radius="0.07" length="0.6"/></geometry>
    </collision>
  </link>
  <link name="link_3">
    <collision>
      <origin xyz="0.1 0 0.1" rpy="0 0 0"/>
      <geometry><box size="0.2 0.12 0.12"/></geometry>
    </collision>
  </link>
  <link name="link_4">
    <collision>
      <origin xyz="0.23 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.05" length="0.46"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.4595 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.05"/></geometry>
    </collision>
  </link>
  <link name="link_5">
    <collision>
      <origin xyz="0.05 0.0565 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.04" length="0.1"/></geometry>
    </collision>
  </link>
  <link name="link_6">
    <collision>
      <origin xyz="-0.005 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.035" length="0.01"/></geometry>
    </collision>
  </link>
  <link name="tool0"/>
  <joint name="joint_1" type="revolute">
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <parent link="base_link"/>
    <child link="link_1"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.14" upper="3.14" effort="0" velocity="3.67"/>
  </joint>
  <joint name="joint_2" type="revolute">
    <origin xyz="0.15 -0.04 0.45" rpy="0 0 0"/>
    <parent link="link_1"/>
    <child link="link_2"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.57" upper="2.79" effort="0" velocity="3.32"/>
  </joint>
  <joint name="joint_3" type="revolute">
    <origin xyz="0 -0.0225 0.6" rpy="0 0 0"/>
    <parent link="link_2"/>
    <child link="link_3"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-3.14" upper="4.61" effort="0" velocity="3.67"/>
  </joint>
  <joint name="joint_4" type="revolute">
    <origin xyz="0.1805 0.0625 0.2" rpy="0 0 0"/>
    <parent link="link_3"/>
    <child link="link_4"/>
    <axis xyz="-1 0 0"/>
    <limit lower="-3.31" upper="3.31" effort="0" velocity="6.98"/>
  </joint>
  <joint name="joint_5" type="revolute">
    <origin xyz="0.4595 -0.0565 0" rpy="0 0 0"/>
    <parent link="link_4"/>
    <child link="link_5"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-3.31" upper="3.31" effort="0" velocity="6.98"/>
  </joint>
  <joint name="joint_6" type="revolute">
    <origin xyz="0.1 0.0565 0" rpy="0 0 0"/>
    <parent link="link_5"/>
    <child link="link_6"/>
    <axis xyz="-1 0 0"/>
    <limit lower="-6.28" upper="6.28" effort="0" velocity="10.47"/>
  </joint>
  <joint name="joint_6-tool0" type="fixed">
    <origin xyz="0 0 0" rpy="3.141592653589793 -1.5707963267948966 0"/>
    <parent link="link_6"/>
    <child link="tool0"/>
  </joint>
</robot>
