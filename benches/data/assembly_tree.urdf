<robot name="khtz_242k_vega_8_profi">
  <link name="world">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/>
    </inertial>
  </link>
  <link name="front">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="4560"/>
      <inertia ixx="2492.8" ixy="0" ixz="0" iyy="3161.6000000000004" iyz="0" izz="3708.7999999999997"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 -0 0"/>
      <geometry>
        <box size="2.4 2 1.6000000000000005"/>
      </geometry>
    </visual>
  </link>
  <link name="front.x_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/>
    </inertial>
  </link>
  <link name="front.y_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/>
    </inertial>
  </link>
  <link name="front.z_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/>
    </inertial>
  </link>
  <link name="front.yaw_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/>
    </inertial>
  </link>
  <link name="front.pitch_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/>
    </inertial>
  </link>
  <link name="fl">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="250"/>
      <inertia ixx="35" ixy="0" ixz="0" iyy="60" iyz="0" izz="35"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 -0 0"/>
      <geometry>
        <box size="1.2 0.4898979485566356 1.2"/>
      </geometry>
    </visual>
  </link>
  <link name="fr">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="250"/>
      <inertia ixx="35" ixy="0" ixz="0" iyy="60" iyz="0" izz="35"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 -0 0"/>
      <geometry>
        <box size="1.2 0.4898979485566356 1.2"/>
      </geometry>
    </visual>
  </link>
  <link name="articulation">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/>
    </inertial>
  </link>
  <link name="rear">
    <inertial>
      <origin xyz="-0.85 0 0" rpy="0 0 0"/>
      <mass value="3040"/>
      <inertia ixx="1509.8666666666668" ixy="0" ixz="0" iyy="1509.8666666666668" iyz="0" izz="2026.6666666666667"/>
    </inertial>
    <visual>
      <origin xyz="-0.85 0 0" rpy="0 -0 0"/>
      <geometry>
        <box size="2 2 1.4000000000000001"/>
      </geometry>
    </visual>
  </link>
  <link name="rl">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="250"/>
      <inertia ixx="35" ixy="0" ixz="0" iyy="60" iyz="0" izz="35"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 -0 0"/>
      <geometry>
        <box size="1.2 0.4898979485566356 1.2"/>
      </geometry>
    </visual>
  </link>
  <link name="rr">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="250"/>
      <inertia ixx="35" ixy="0" ixz="0" iyy="60" iyz="0" izz="35"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 -0 0"/>
      <geometry>
        <box size="1.2 0.4898979485566356 1.2"/>
      </geometry>
    </visual>
  </link>
  <link name="sower">
    <inertial>
      <origin xyz="-2.5999999999999996 0 0.25" rpy="0 0 0"/>
      <mass value="2500"/>
      <inertia ixx="6833.333333333333" ixy="0" ixz="0" iyy="1133.3333333333333" iyz="0" izz="7366.666666666667"/>
    </inertial>
    <visual>
      <origin xyz="-2.5999999999999996 0 0.25" rpy="0 -0 0"/>
      <geometry>
        <box size="2 5.6 1.199999999999999"/>
      </geometry>
    </visual>
  </link>
  <link name="hitch.yaw_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/>
    </inertial>
  </link>
  <link name="hitch.pitch_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/>
    </inertial>
  </link>
  <link name="sl">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="60"/>
      <inertia ixx="2.5" ixy="0" ixz="0" iyy="4" iyz="0" izz="2.5"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 -0 0"/>
      <geometry>
        <box size="0.6324555320336759 0.31622776601683794 0.6324555320336759"/>
      </geometry>
    </visual>
  </link>
  <link name="sr">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="60"/>
      <inertia ixx="2.5" ixy="0" ixz="0" iyy="4" iyz="0" izz="2.5"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="0 -0 0"/>
      <geometry>
        <box size="0.6324555320336759 0.31622776601683794 0.6324555320336759"/>
      </geometry>
    </visual>
  </link>
  <joint name="front.x" type="prismatic">
    <origin xyz="0 0 0" rpy="0 -0 0"/>
    <parent link="world"/>
    <child link="front.x_link"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1000" upper="1000" effort="0" velocity="0"/>
  </joint>
  <joint name="front.y" type="prismatic">
    <origin xyz="0 0 0" rpy="0 -0 0"/>
    <parent link="front.x_link"/>
    <child link="front.y_link"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1000" upper="1000" effort="0" velocity="0"/>
  </joint>
  <joint name="front.z" type="prismatic">
    <origin xyz="0 0 0" rpy="0 -0 0"/>
    <parent link="front.y_link"/>
    <child link="front.z_link"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1000" upper="1000" effort="0" velocity="0"/>
  </joint>
  <joint name="front.yaw" type="revolute">
    <origin xyz="0 0 0" rpy="0 -0 0"/>
    <parent link="front.z_link"/>
    <child link="front.yaw_link"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="0" velocity="0"/>
  </joint>
  <joint name="front.pitch" type="revolute">
    <origin xyz="0 0 0" rpy="0 -0 0"/>
    <parent link="front.yaw_link"/>
    <child link="front.pitch_link"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="0" velocity="0"/>
  </joint>
  <joint name="front.roll" type="revolute">
    <origin xyz="0 0 0" rpy="0 -0 0"/>
    <parent link="front.pitch_link"/>
    <child link="front"/>
    <axis xyz="1 0 0"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="0" velocity="0"/>
  </joint>
  <joint name="spin_fl" type="revolute">
    <origin xyz="0.6799999999999999 0.93 -0.30000000000000004" rpy="0 -0 0"/>
    <parent link="front"/>
    <child link="fl"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="0" velocity="0"/>
  </joint>
  <joint name="spin_fr" type="revolute">
    <origin xyz="0.6799999999999999 -0.93 -0.30000000000000004" rpy="0 -0 0"/>
    <parent link="front"/>
    <child link="fr"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="0" velocity="0"/>
  </joint>
  <joint name="psi" type="revolute">
    <origin xyz="-0.75 0 -0.09999999999999998" rpy="0 -0 0"/>
    <parent link="front"/>
    <child link="articulation"/>
    <axis xyz="-0 -0 -1"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="0" velocity="0"/>
  </joint>
  <joint name="oscillation" type="revolute">
    <origin xyz="0 0 0" rpy="0 -0 0"/>
    <parent link="articulation"/>
    <child link="rear"/>
    <axis xyz="1 0 0"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="0" velocity="0"/>
  </joint>
  <joint name="spin_rl" type="revolute">
    <origin xyz="-1.43 0.93 -0.20000000000000007" rpy="0 -0 0"/>
    <parent link="rear"/>
    <child link="rl"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="0" velocity="0"/>
  </joint>
  <joint name="spin_rr" type="revolute">
    <origin xyz="-1.43 -0.93 -0.20000000000000007" rpy="0 -0 0"/>
    <parent link="rear"/>
    <child link="rr"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="0" velocity="0"/>
  </joint>
  <joint name="hitch.yaw" type="revolute">
    <origin xyz="-3 0 -0.35" rpy="0 -0 0"/>
    <parent link="rear"/>
    <child link="hitch.yaw_link"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="0" velocity="0"/>
  </joint>
  <joint name="hitch.pitch" type="revolute">
    <origin xyz="0 0 0" rpy="0 -0 0"/>
    <parent link="hitch.yaw_link"/>
    <child link="hitch.pitch_link"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="0" velocity="0"/>
  </joint>
  <joint name="hitch.roll" type="revolute">
    <origin xyz="0 0 0" rpy="0 -0 0"/>
    <parent link="hitch.pitch_link"/>
    <child link="sower"/>
    <axis xyz="1 0 0"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="0" velocity="0"/>
  </joint>
  <joint name="spin_sl" type="revolute">
    <origin xyz="-2.2 1.5 -0.12000000000000005" rpy="0 -0 0"/>
    <parent link="sower"/>
    <child link="sl"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="0" velocity="0"/>
  </joint>
  <joint name="spin_sr" type="revolute">
    <origin xyz="-2.2 -1.5 -0.12000000000000005" rpy="0 -0 0"/>
    <parent link="sower"/>
    <child link="sr"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="0" velocity="0"/>
  </joint>
</robot>