<?xml version="1.0"?>
<!-- A small arm written for mikp's tests: every joint kind mikp supports (revolute, continuous,
     prismatic, fixed, mimic), rotated origins, rotated inertial frames, and the extra elements
     real URDFs carry (gazebo, transmission, ros2_control, materials), which must be skipped. -->
<robot name="test_arm">
  <material name="grey"><color rgba="0.5 0.5 0.5 1"/></material>
  <link name="base">
    <inertial><origin xyz="0 0 0.05"/><mass value="2.0"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
    <collision><geometry><box size="0.2 0.2 0.1"/></geometry></collision>
  </link>
  <link name="upper">
    <inertial><origin xyz="0.1 0.01 0.02" rpy="0.3 -0.2 0.1"/><mass value="1.2"/><inertia ixx="0.002" ixy="0.0001" ixz="0" iyy="0.003" iyz="0" izz="0.004"/></inertial>
    <visual><geometry><cylinder radius="0.03" length="0.2"/></geometry><material name="grey"/></visual>
  </link>
  <link name="fore">
    <inertial><origin xyz="0.12 0 0"/><mass value="0.8"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
  </link>
  <link name="slider">
    <inertial><origin xyz="0 0 0.02"/><mass value="0.3"/><inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.0001" iyz="0" izz="0.0001"/></inertial>
  </link>
  <link name="wrist">
    <inertial><origin xyz="0 0.01 0"/><mass value="0.2"/><inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.0001" iyz="0" izz="0.0001"/></inertial>
  </link>
  <link name="finger_a"><inertial><mass value="0.05"/><inertia ixx="1e-6" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="1e-6"/></inertial></link>
  <link name="finger_b"><inertial><mass value="0.05"/><inertia ixx="1e-6" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="1e-6"/></inertial></link>
  <link name="tool"/>
  <joint name="shoulder" type="revolute">
    <parent link="base"/><child link="upper"/>
    <origin xyz="0 0 0.1" rpy="0.1 0.2 0.3"/><axis xyz="0 0 1"/>
    <limit lower="-2.5" upper="2.5" effort="10" velocity="2"/>
    <safety_controller soft_lower_limit="-2.4" soft_upper_limit="2.4" k_position="10" k_velocity="1"/>
  </joint>
  <joint name="elbow" type="revolute">
    <parent link="upper"/><child link="fore"/>
    <origin xyz="0.25 0 0" rpy="-0.4 0 0.2"/><axis xyz="0 1 1"/>
    <limit lower="-2" upper="2" effort="5" velocity="3"/>
  </joint>
  <joint name="extend" type="prismatic">
    <parent link="fore"/><child link="slider"/>
    <origin xyz="0.2 0.01 0" rpy="0 0.5 0"/><axis xyz="1 0 0"/>
    <limit lower="0" upper="0.1" effort="50" velocity="0.2"/>
  </joint>
  <joint name="twist" type="continuous">
    <parent link="slider"/><child link="wrist"/>
    <origin xyz="0.05 0 0.01" rpy="0.2 0.1 -0.3"/><axis xyz="1 0.2 0"/>
  </joint>
  <joint name="finger_a_joint" type="prismatic">
    <parent link="wrist"/><child link="finger_a"/>
    <origin xyz="0.03 0.01 0"/><axis xyz="0 1 0"/>
    <limit lower="0" upper="0.04" effort="1" velocity="0.1"/>
  </joint>
  <joint name="finger_b_joint" type="prismatic">
    <parent link="wrist"/><child link="finger_b"/>
    <origin xyz="0.03 -0.01 0"/><axis xyz="0 -1 0"/>
    <limit lower="0" upper="0.061" effort="1" velocity="0.1"/>
    <mimic joint="finger_a_joint" multiplier="1.5" offset="0.001"/>
  </joint>
  <joint name="tool_fixed" type="fixed">
    <parent link="wrist"/><child link="tool"/>
    <origin xyz="0.08 0 0" rpy="0 1.5707963 0"/>
  </joint>
  <transmission name="shoulder_trans"><type>transmission_interface/SimpleTransmission</type>
    <joint name="shoulder"><hardwareInterface>EffortJointInterface</hardwareInterface></joint>
    <actuator name="shoulder_motor"><mechanicalReduction>1</mechanicalReduction></actuator></transmission>
  <gazebo reference="upper"><material>Gazebo/Grey</material><sensor name="cam" type="camera"><update_rate>30</update_rate></sensor></gazebo>
  <ros2_control name="arm" type="system"><hardware><plugin>mock_components/GenericSystem</plugin></hardware>
    <joint name="shoulder"><command_interface name="position"/></joint></ros2_control>
</robot>
