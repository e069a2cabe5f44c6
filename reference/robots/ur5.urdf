<?xml version="1.0"?>
<!-- graspcert built-in arm "ur5": a 6-joint arm of the UR5 family.

     Kinematics: Universal Robots' published standard Denavit-Hartenberg parameters of
     the UR5 (CB-series), T_i = Rz(theta_i) Tz(d_i) Tx(a_i) Rx(alpha_i):

        joint            d (m)      a (m)     alpha (rad)
        shoulder_pan     0.089159   0          pi/2
        shoulder_lift    0         -0.425      0
        elbow            0         -0.39225    0
        wrist_1          0.10915    0          pi/2
        wrist_2          0.09465    0         -pi/2
        wrist_3          0.0823     0          0

     Written as URDF: each joint turns its child link about the child frame's z axis,
     and the fixed part Tz(d) Tx(a) Rx(alpha) of link i is the <origin> of joint i+1
     (xyz = "a 0 d", rpy = "alpha 0 0"); the last one is the fixed joint to tool0, the
     tool flange.  The base frame is the DH base frame, so at the zero configuration
     tool0 is at (a2 + a3, -(d4 + d6), d1 - d5) = (-0.81725, -0.19145, -0.005491).

     Limits as published for the UR5: every joint +-2 pi rad (+-360 degrees), 180
     degrees/s (pi rad/s); torques 150 N m at the base, shoulder and elbow, 28 N m at
     the wrists.

     Collision bodies: cylinders only, sized from the published outline (a base of
     about 150 mm diameter, joint housings of about 150 mm at the shoulder and elbow,
     about 95 mm at the wrists, the upper arm offset 135.85 mm along the shoulder axis,
     the forearm 16.15 mm), generous rather than tight.  They are an approximate cover
     written for this project, not the vendor's meshes. -->
<robot name="ur5">
  <link name="base_link">
    <collision>
      <origin xyz="0 0 0.043" rpy="0 0 0"/>
      <geometry><cylinder radius="0.076" length="0.086"/></geometry>
    </collision>
  </link>

  <joint name="shoulder_pan_joint" type="revolute">
    <parent link="base_link"/>
    <child link="shoulder_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="150" velocity="3.141592653589793"/>
  </joint>
  <link name="shoulder_link">
    <!-- the column round the base joint, up past the shoulder axis -->
    <collision>
      <origin xyz="0 0 0.09" rpy="0 0 0"/>
      <geometry><cylinder radius="0.076" length="0.15"/></geometry>
    </collision>
  </link>

  <joint name="shoulder_lift_joint" type="revolute">
    <parent link="shoulder_link"/>
    <child link="upper_arm_link"/>
    <origin xyz="0 0 0.089159" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="150" velocity="3.141592653589793"/>
  </joint>
  <link name="upper_arm_link">
    <!-- the shoulder housing round the shoulder axis -->
    <collision>
      <origin xyz="0 0 0.068" rpy="0 0 0"/>
      <geometry><cylinder radius="0.076" length="0.17"/></geometry>
    </collision>
    <!-- the upper arm tube towards the elbow (along -x, 0.13585 along the axis) -->
    <collision>
      <origin xyz="-0.2125 0 0.13585" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.06" length="0.425"/></geometry>
    </collision>
  </link>

  <joint name="elbow_joint" type="revolute">
    <parent link="upper_arm_link"/>
    <child link="forearm_link"/>
    <origin xyz="-0.425 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="150" velocity="3.141592653589793"/>
  </joint>
  <link name="forearm_link">
    <!-- the elbow housing round the elbow axis -->
    <collision>
      <origin xyz="0 0 0.075" rpy="0 0 0"/>
      <geometry><cylinder radius="0.065" length="0.17"/></geometry>
    </collision>
    <!-- the forearm tube towards the wrist (along -x, 0.01615 along the axis) -->
    <collision>
      <origin xyz="-0.196125 0 0.01615" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.05" length="0.39225"/></geometry>
    </collision>
  </link>

  <joint name="wrist_1_joint" type="revolute">
    <parent link="forearm_link"/>
    <child link="wrist_1_link"/>
    <origin xyz="-0.39225 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="28" velocity="3.141592653589793"/>
  </joint>
  <link name="wrist_1_link">
    <collision>
      <origin xyz="0 0 0.06" rpy="0 0 0"/>
      <geometry><cylinder radius="0.047" length="0.13"/></geometry>
    </collision>
  </link>

  <joint name="wrist_2_joint" type="revolute">
    <parent link="wrist_1_link"/>
    <child link="wrist_2_link"/>
    <origin xyz="0 0 0.10915" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="28" velocity="3.141592653589793"/>
  </joint>
  <link name="wrist_2_link">
    <collision>
      <origin xyz="0 0 0.05" rpy="0 0 0"/>
      <geometry><cylinder radius="0.047" length="0.12"/></geometry>
    </collision>
  </link>

  <joint name="wrist_3_joint" type="revolute">
    <parent link="wrist_2_link"/>
    <child link="wrist_3_link"/>
    <origin xyz="0 0 0.09465" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="28" velocity="3.141592653589793"/>
  </joint>
  <link name="wrist_3_link">
    <collision>
      <origin xyz="0 0 0.02" rpy="0 0 0"/>
      <geometry><cylinder radius="0.046" length="0.125"/></geometry>
    </collision>
  </link>

  <joint name="tool0_joint" type="fixed">
    <parent link="wrist_3_link"/>
    <child link="tool0"/>
    <origin xyz="0 0 0.0823" rpy="0 0 0"/>
  </joint>
  <link name="tool0"/>
</robot>
