<?xml version="1.0"?>
<!-- graspcert built-in arm "panda": a 7-joint arm of the Franka Emika Panda family,
     with its two-finger hand.

     Kinematics: Franka's published modified (Craig) Denavit-Hartenberg parameters,
     T_i = Rx(alpha_{i-1}) Tx(a_{i-1}) Rz(theta_i) Tz(d_i):

        joint     a (m)     d (m)    alpha (rad)
        1         0         0.333     0
        2         0         0        -pi/2
        3         0         0.316     pi/2
        4         0.0825    0         pi/2
        5        -0.0825    0.384    -pi/2
        6         0         0         pi/2
        7         0.088     0         pi/2
        flange    0         0.107     0

     Written as URDF: joint i's <origin> is Rx(alpha) Tx(a) Tz(d), that is
     xyz = "a  -d sin(alpha)  d cos(alpha)", rpy = "alpha 0 0", and the joint turns its
     child about that frame's z axis.  The flange (panda_link8) is on a fixed joint.
     The hand is fixed to the flange turned -pi/4 about z; its fingers slide 0 to 40 mm
     each along the hand's y axis from 58.4 mm above the flange (the second finger
     mimics the first), and the tool centre point panda_hand_tcp is 103.4 mm above the
     flange.

     Limits as published in Franka's datasheet (rad, rad/s, N m):
        1  -2.8973  2.8973   2.1750  87        5  -2.8973  2.8973  2.6100  12
        2  -1.7628  1.7628   2.1750  87        6  -0.0175  3.7525  2.6100  12
        3  -2.8973  2.8973   2.1750  87        7  -2.8973  2.8973  2.6100  12
        4  -3.0718 -0.0698   2.1750  87        fingers 0 to 0.04 m, 0.2 m/s

     Collision bodies: spheres, cylinders and boxes sized from the published outline
     (housings of about 130-150 mm, the forearm and upper arm tubes of about 120 mm),
     generous rather than tight; an approximate cover written for this project, not
     the vendor's meshes. -->
<robot name="panda">
  <link name="panda_link0">
    <collision>
      <origin xyz="0 0 0.09" rpy="0 0 0"/>
      <geometry><cylinder radius="0.09" length="0.18"/></geometry>
    </collision>
    <!-- the rear connector block -->
    <collision>
      <origin xyz="-0.1 0 0.05" rpy="0 0 0"/>
      <geometry><box size="0.12 0.14 0.1"/></geometry>
    </collision>
  </link>

  <joint name="panda_joint1" type="revolute">
    <parent link="panda_link0"/>
    <child link="panda_link1"/>
    <origin xyz="0 0 0.333" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" effort="87" velocity="2.1750"/>
  </joint>
  <link name="panda_link1">
    <collision>
      <origin xyz="0 0 -0.09" rpy="0 0 0"/>
      <geometry><cylinder radius="0.07" length="0.22"/></geometry>
    </collision>
    <collision>
      <geometry><sphere radius="0.075"/></geometry>
    </collision>
  </link>

  <joint name="panda_joint2" type="revolute">
    <parent link="panda_link1"/>
    <child link="panda_link2"/>
    <origin xyz="0 0 0" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.7628" upper="1.7628" effort="87" velocity="2.1750"/>
  </joint>
  <link name="panda_link2">
    <!-- the shoulder housing round joint 2 -->
    <collision>
      <geometry><cylinder radius="0.07" length="0.16"/></geometry>
    </collision>
    <!-- the upper arm towards joint 3 (along -y) -->
    <collision>
      <origin xyz="0 -0.12 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.065" length="0.2"/></geometry>
    </collision>
  </link>

  <joint name="panda_joint3" type="revolute">
    <parent link="panda_link2"/>
    <child link="panda_link3"/>
    <origin xyz="0 -0.316 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" effort="87" velocity="2.1750"/>
  </joint>
  <link name="panda_link3">
    <collision>
      <origin xyz="0 0 -0.06" rpy="0 0 0"/>
      <geometry><cylinder radius="0.065" length="0.14"/></geometry>
    </collision>
    <collision>
      <geometry><sphere radius="0.065"/></geometry>
    </collision>
    <!-- the elbow housing round joint 4 -->
    <collision>
      <origin xyz="0.0825 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.07"/></geometry>
    </collision>
  </link>

  <joint name="panda_joint4" type="revolute">
    <parent link="panda_link3"/>
    <child link="panda_link4"/>
    <origin xyz="0.0825 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.0718" upper="-0.0698" effort="87" velocity="2.1750"/>
  </joint>
  <link name="panda_link4">
    <collision>
      <geometry><sphere radius="0.07"/></geometry>
    </collision>
    <!-- from the elbow over to the forearm's axis -->
    <collision>
      <origin xyz="-0.04 0.05 0" rpy="0 0 0"/>
      <geometry><box size="0.16 0.16 0.13"/></geometry>
    </collision>
  </link>

  <joint name="panda_joint5" type="revolute">
    <parent link="panda_link4"/>
    <child link="panda_link5"/>
    <origin xyz="-0.0825 0.384 0" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" effort="12" velocity="2.6100"/>
  </joint>
  <link name="panda_link5">
    <!-- the forearm, along joint 5's axis -->
    <collision>
      <origin xyz="0 0 -0.22" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.34"/></geometry>
    </collision>
    <collision>
      <geometry><sphere radius="0.065"/></geometry>
    </collision>
  </link>

  <joint name="panda_joint6" type="revolute">
    <parent link="panda_link5"/>
    <child link="panda_link6"/>
    <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.0175" upper="3.7525" effort="12" velocity="2.6100"/>
  </joint>
  <link name="panda_link6">
    <collision>
      <geometry><cylinder radius="0.065" length="0.14"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.088 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.062"/></geometry>
    </collision>
  </link>

  <joint name="panda_joint7" type="revolute">
    <parent link="panda_link6"/>
    <child link="panda_link7"/>
    <origin xyz="0.088 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" effort="12" velocity="2.6100"/>
  </joint>
  <link name="panda_link7">
    <collision>
      <origin xyz="0 0 0.04" rpy="0 0 0"/>
      <geometry><cylinder radius="0.055" length="0.14"/></geometry>
    </collision>
  </link>

  <joint name="panda_joint8" type="fixed">
    <parent link="panda_link7"/>
    <child link="panda_link8"/>
    <origin xyz="0 0 0.107" rpy="0 0 0"/>
  </joint>
  <link name="panda_link8"/>

  <joint name="panda_hand_joint" type="fixed">
    <parent link="panda_link8"/>
    <child link="panda_hand"/>
    <origin xyz="0 0 0" rpy="0 0 -0.7853981633974483"/>
  </joint>
  <link name="panda_hand">
    <collision>
      <origin xyz="0 0 0.03" rpy="0 0 0"/>
      <geometry><box size="0.065 0.21 0.06"/></geometry>
    </collision>
  </link>

  <joint name="panda_finger_joint1" type="prismatic">
    <parent link="panda_hand"/>
    <child link="panda_leftfinger"/>
    <origin xyz="0 0 0.0584" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0.0" upper="0.04" effort="20" velocity="0.2"/>
  </joint>
  <link name="panda_leftfinger">
    <collision>
      <origin xyz="0 0.012 0.025" rpy="0 0 0"/>
      <geometry><box size="0.022 0.024 0.05"/></geometry>
    </collision>
  </link>

  <joint name="panda_finger_joint2" type="prismatic">
    <parent link="panda_hand"/>
    <child link="panda_rightfinger"/>
    <origin xyz="0 0 0.0584" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0.0" upper="0.04" effort="20" velocity="0.2"/>
    <mimic joint="panda_finger_joint1" multiplier="1" offset="0"/>
  </joint>
  <link name="panda_rightfinger">
    <collision>
      <origin xyz="0 -0.012 0.025" rpy="0 0 0"/>
      <geometry><box size="0.022 0.024 0.05"/></geometry>
    </collision>
  </link>

  <joint name="panda_hand_tcp_joint" type="fixed">
    <parent link="panda_hand"/>
    <child link="panda_hand_tcp"/>
    <origin xyz="0 0 0.1034" rpy="0 0 0"/>
  </joint>
  <link name="panda_hand_tcp"/>
</robot>
