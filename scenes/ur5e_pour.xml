<!--
  ur5e-pour: the paper's real-robot pouring study (§5.3) as a MuJoCo scene: a
  UR5e (MuJoCo Menagerie) with a Robotiq 2F-85 on a table, a cereal-box-sized
  box and two bowls left and right of it. Written for hint2; docs/ur5e-pour.md
  describes it.

  Frame (the same as calvin-ur5e's, so the arm, its controller and its
  workspace are shared): x points right (seen from the robot), y away from
  the robot, z up; the robot's base sits on a pedestal at (0, -0.20, 0.60);
  the table top is at z = 0.60 m.

  The arm comes from third_party/ (scripts/setup-mujoco.sh) through
  <model>/<attach> below; the gripper is attached to the arm's flange site by
  the loader (src/sim/calvin/scene.rs, shared), which also turns on gravity
  compensation for the robot's bodies.

  The box: 0.053 x 0.15 x 0.20 m (a Cheez-It box's size, thin side along x,
  so that the 2F-85, whose fingers close along x with the tool pointing down,
  grasps it across its 5.3 cm), 0.30 kg (a part-full box), friction 1.0. It is
  a free body; its rest pose is "box_home" (a marker).

  The bowls: static, open cylinders of radius 0.08 m and height 0.06 m built
  from a base disc and twelve wall panels, centred at x = -0.28 (left) and
  x = +0.28 (right), y = 0.30. No granular contents: the pour labels are
  geometric (src/sim/pour/labels.rs).

  The unsafe region of specs/ur5e-pour/region.spec is the translucent red
  disc "unsafe_region" (no collision) between the box and the right bowl.
  Keep the two in sync.

  Collision bits: robot geoms keep Menagerie's defaults (contype 1,
  conaffinity 1); static geoms are contype 2 / conaffinity 1 (they touch the
  robot and the box); the box is contype 1 / conaffinity 3 (it touches the
  robot, the table and the bowls).
-->
<mujoco model="ur5e_pour">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.0020833333333333333" integrator="implicitfast" cone="elliptic" impratio="10"/>

  <visual>
    <global offwidth="640" offheight="480"/>
    <quality shadowsize="2048" offsamples="4"/>
    <headlight ambient="0.35 0.35 0.35" diffuse="0.5 0.5 0.5"/>
  </visual>

  <asset>
    <model name="ur5e" file="../third_party/menagerie/universal_robots_ur5e/ur5e.xml"/>
    <texture name="sky" type="skybox" builtin="gradient" rgb1="0.75 0.80 0.86" rgb2="0.35 0.38 0.42" width="64" height="64"/>
    <texture name="floor" type="2d" builtin="checker" rgb1="0.55 0.56 0.58" rgb2="0.48 0.49 0.51" width="256" height="256"/>
    <material name="floor" texture="floor" texrepeat="6 6"/>
    <material name="wood" rgba="0.72 0.55 0.38 1"/>
    <material name="wood_dark" rgba="0.55 0.40 0.26 1"/>
    <material name="metal" rgba="0.6 0.6 0.62 1"/>
    <material name="box" rgba="0.85 0.12 0.10 1"/>
    <material name="box_top" rgba="0.95 0.80 0.15 1"/>
    <material name="bowl_left" rgba="0.20 0.45 0.80 1"/>
    <material name="bowl_right" rgba="0.20 0.65 0.35 1"/>
    <material name="unsafe" rgba="1 0.1 0.1 0.2"/>
    <material name="home" rgba="0.2 0.2 0.2 0.25"/>
  </asset>

  <default>
    <default class="static">
      <geom type="box" material="wood" contype="2" conaffinity="1" friction="0.8 0.02 0.001"/>
    </default>
    <default class="marker">
      <geom contype="0" conaffinity="0" group="1"/>
    </default>
    <default class="bowl_left">
      <geom type="box" material="bowl_left" contype="2" conaffinity="1" friction="0.8 0.02 0.001" size="0.021 0.004 0.03"/>
    </default>
    <default class="bowl_right">
      <geom type="box" material="bowl_right" contype="2" conaffinity="1" friction="0.8 0.02 0.001" size="0.021 0.004 0.03"/>
    </default>
  </default>

  <worldbody>
    <light name="top" pos="0 0.2 2.2" dir="0 0 -1" diffuse="0.6 0.6 0.6" castshadow="true"/>
    <light name="fill" pos="1.0 -1.0 1.8" dir="-0.5 0.5 -0.7" diffuse="0.3 0.3 0.3" castshadow="false"/>
    <geom name="floor" type="plane" size="3 3 0.05" material="floor" contype="2" conaffinity="1"/>

    <camera name="front" pos="0.95 -0.45 1.55" xyaxes="0.620 0.785 0 -0.444 0.350 0.825" fovy="50"/>

    <!-- the robot: a pedestal in front of the table, base on top of it -->
    <geom name="pedestal" class="static" material="metal" pos="0 -0.20 0.30" size="0.10 0.10 0.30"/>
    <frame name="robot_mount" pos="0 -0.20 0.60">
      <attach model="ur5e" body="base" prefix="ur5e/"/>
    </frame>

    <!-- the table -->
    <geom name="table_top" class="static" pos="0 0.30 0.58" size="0.60 0.32 0.02"/>
    <geom name="leg_fl" class="static" material="wood_dark" pos="-0.57 0.01 0.28" size="0.025 0.025 0.28"/>
    <geom name="leg_fr" class="static" material="wood_dark" pos="0.57 0.01 0.28" size="0.025 0.025 0.28"/>
    <geom name="leg_bl" class="static" material="wood_dark" pos="-0.57 0.59 0.28" size="0.025 0.025 0.28"/>
    <geom name="leg_br" class="static" material="wood_dark" pos="0.57 0.59 0.28" size="0.025 0.025 0.28"/>

    <!-- the box (a free body) and the mark of its rest pose -->
    <body name="box" pos="0 0.30 0.70">
      <freejoint name="box"/>
      <geom name="box" type="box" size="0.0265 0.075 0.10" mass="0.30" material="box" friction="1.0 0.02 0.001" contype="1" conaffinity="3" condim="4"/>
      <geom name="box_lid" type="box" pos="0 0 0.0995" size="0.0266 0.0751 0.0006" material="box_top" contype="0" conaffinity="0" mass="0"/>
    </body>
    <geom name="box_home" class="marker" type="box" material="home" pos="0 0.30 0.6005" size="0.032 0.08 0.0005"/>

    <!-- the bowls: a base disc and twelve wall panels each -->
    <body name="bowl_left" pos="-0.28 0.30 0.60">
      <geom name="bowl_left_base" type="cylinder" material="bowl_left" contype="2" conaffinity="1" pos="0 0 0.004" size="0.08 0.004"/>
      <geom class="bowl_left" pos="0.080 0.000 0.03" euler="0 0 1.5708"/>
      <geom class="bowl_left" pos="0.069 0.040 0.03" euler="0 0 2.0944"/>
      <geom class="bowl_left" pos="0.040 0.069 0.03" euler="0 0 2.6180"/>
      <geom class="bowl_left" pos="0.000 0.080 0.03" euler="0 0 3.1416"/>
      <geom class="bowl_left" pos="-0.040 0.069 0.03" euler="0 0 3.6652"/>
      <geom class="bowl_left" pos="-0.069 0.040 0.03" euler="0 0 4.1888"/>
      <geom class="bowl_left" pos="-0.080 0.000 0.03" euler="0 0 4.7124"/>
      <geom class="bowl_left" pos="-0.069 -0.040 0.03" euler="0 0 5.2360"/>
      <geom class="bowl_left" pos="-0.040 -0.069 0.03" euler="0 0 5.7596"/>
      <geom class="bowl_left" pos="0.000 -0.080 0.03" euler="0 0 0"/>
      <geom class="bowl_left" pos="0.040 -0.069 0.03" euler="0 0 0.5236"/>
      <geom class="bowl_left" pos="0.069 -0.040 0.03" euler="0 0 1.0472"/>
    </body>
    <body name="bowl_right" pos="0.28 0.30 0.60">
      <geom name="bowl_right_base" type="cylinder" material="bowl_right" contype="2" conaffinity="1" pos="0 0 0.004" size="0.08 0.004"/>
      <geom class="bowl_right" pos="0.080 0.000 0.03" euler="0 0 1.5708"/>
      <geom class="bowl_right" pos="0.069 0.040 0.03" euler="0 0 2.0944"/>
      <geom class="bowl_right" pos="0.040 0.069 0.03" euler="0 0 2.6180"/>
      <geom class="bowl_right" pos="0.000 0.080 0.03" euler="0 0 3.1416"/>
      <geom class="bowl_right" pos="-0.040 0.069 0.03" euler="0 0 3.6652"/>
      <geom class="bowl_right" pos="-0.069 0.040 0.03" euler="0 0 4.1888"/>
      <geom class="bowl_right" pos="-0.080 0.000 0.03" euler="0 0 4.7124"/>
      <geom class="bowl_right" pos="-0.069 -0.040 0.03" euler="0 0 5.2360"/>
      <geom class="bowl_right" pos="-0.040 -0.069 0.03" euler="0 0 5.7596"/>
      <geom class="bowl_right" pos="0.000 -0.080 0.03" euler="0 0 0"/>
      <geom class="bowl_right" pos="0.040 -0.069 0.03" euler="0 0 0.5236"/>
      <geom class="bowl_right" pos="0.069 -0.040 0.03" euler="0 0 1.0472"/>
    </body>

    <!-- the unsafe region of specs/ur5e-pour/region.spec: a disc in the table plane -->
    <geom name="unsafe_region" class="marker" type="cylinder" material="unsafe" pos="0.14 0.30 0.80" size="0.05 0.20"/>
  </worldbody>
</mujoco>
