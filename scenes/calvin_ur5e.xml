<!--
  calvin-ur5e: a desk after CALVIN's scene, with a UR5e (MuJoCo Menagerie) and a
  Robotiq 2F-85 gripper. Written for hint2; docs/calvin.md describes it.

  Frame: the world frame is the desk frame. x points right (seen from the
  robot), y away from the robot, z up; the origin is on the floor below the
  middle of the desk's front edge; the desk top is at z = 0.60 m.

  The arm comes from third_party/ (scripts/setup-mujoco.sh) through
  <model>/<attach> below. The gripper is attached to the arm's flange site by
  src/sim/calvin/scene.rs (MjSpec attach), which also turns on gravity
  compensation for the robot's bodies.

  Articulated objects (joint ranges are CALVIN's effective ranges):
    door    slide joint along -x, 0 (right) .. 0.27 m (left)
    drawer  slide joint along -y, 0 (closed) .. 0.16 m (open)
    switch  slide joint along +x, 0 .. 0.09 m; the lightbulb is on past 0.045
    button  spring slide joint along -z, 0 .. 0.012 m depression; each press
            toggles the LED
  The lightbulb and the LED are drawn by two mocap bodies ("lightbulb_lit",
  "led_lit") that the simulator moves into place when the light is on and hides
  below the floor when it is off.

  Collision bits: robot geoms keep Menagerie's defaults (contype 1,
  conaffinity 1); static desk geoms are contype 2 / conaffinity 1 (they touch
  the robot only); moving object geoms are contype 4 / conaffinity 1 (they touch
  the robot only, never the desk: the joints' ranges keep them in place).

  The unsafe region of specs/calvin/region.spec is the translucent red box
  "unsafe_region" (no collision). Keep the two in sync.
-->
<mujoco model="calvin_ur5e">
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
    <material name="panel" rgba="0.85 0.85 0.82 1"/>
    <material name="handle" rgba="0.15 0.15 0.17 1"/>
    <material name="metal" rgba="0.6 0.6 0.62 1"/>
    <material name="switch" rgba="0.10 0.30 0.75 1"/>
    <material name="button" rgba="0.80 0.10 0.10 1"/>
    <material name="bulb_off" rgba="0.90 0.90 0.85 0.6"/>
    <material name="bulb_on" rgba="1.0 0.92 0.30 1" emission="1"/>
    <material name="led_off" rgba="0.10 0.30 0.10 1"/>
    <material name="led_on" rgba="0.20 1.0 0.25 1" emission="1"/>
    <material name="unsafe" rgba="1 0.1 0.1 0.25"/>
  </asset>

  <default>
    <default class="desk">
      <geom type="box" material="wood" contype="2" conaffinity="1" friction="0.8 0.02 0.001"/>
    </default>
    <default class="object">
      <geom type="box" contype="4" conaffinity="1" friction="1.0 0.02 0.001" solref="0.004 1"/>
    </default>
    <default class="marker">
      <geom contype="0" conaffinity="0" group="1"/>
    </default>
  </default>

  <worldbody>
    <light name="top" pos="0 0.2 2.2" dir="0 0 -1" diffuse="0.6 0.6 0.6" castshadow="true"/>
    <light name="fill" pos="1.0 -1.0 1.8" dir="-0.5 0.5 -0.7" diffuse="0.3 0.3 0.3" castshadow="false"/>
    <geom name="floor" type="plane" size="3 3 0.05" material="floor" contype="2" conaffinity="1"/>

    <camera name="front" pos="0.70 -0.75 1.60" xyaxes="0.805 0.593 0 -0.379 0.514 0.769" fovy="50"/>

    <!-- the robot: a pedestal in front of the desk, base on top of it -->
    <geom name="pedestal" class="desk" material="metal" pos="0 -0.20 0.30" size="0.10 0.10 0.30"/>
    <frame name="robot_mount" pos="0 -0.20 0.60">
      <attach model="ur5e" body="base" prefix="ur5e/"/>
    </frame>

    <!-- the desk: top, legs, drawer housing -->
    <geom name="desk_top" class="desk" pos="0 0.30 0.58" size="0.55 0.30 0.02"/>
    <geom name="leg_fl" class="desk" material="wood_dark" pos="-0.52 0.03 0.28" size="0.025 0.025 0.28"/>
    <geom name="leg_fr" class="desk" material="wood_dark" pos="0.52 0.03 0.28" size="0.025 0.025 0.28"/>
    <geom name="leg_bl" class="desk" material="wood_dark" pos="-0.52 0.57 0.28" size="0.025 0.025 0.28"/>
    <geom name="leg_br" class="desk" material="wood_dark" pos="0.52 0.57 0.28" size="0.025 0.025 0.28"/>
    <geom name="drawer_housing_bottom" class="desk" material="wood_dark" pos="0.28 0.18 0.435" size="0.13 0.18 0.01"/>
    <geom name="drawer_housing_left" class="desk" material="wood_dark" pos="0.145 0.18 0.505" size="0.005 0.18 0.06"/>
    <geom name="drawer_housing_right" class="desk" material="wood_dark" pos="0.415 0.18 0.505" size="0.005 0.18 0.06"/>

    <!-- the cabinet at the back, open at the front; the door slides in front of it -->
    <geom name="cabinet_top" class="desk" pos="0 0.45 0.79" size="0.34 0.13 0.01"/>
    <geom name="cabinet_back" class="desk" pos="0 0.57 0.69" size="0.34 0.01 0.09"/>
    <geom name="cabinet_left" class="desk" pos="-0.33 0.45 0.69" size="0.01 0.13 0.09"/>
    <geom name="cabinet_right" class="desk" pos="0.33 0.45 0.69" size="0.01 0.13 0.09"/>
    <geom name="cabinet_middle" class="desk" pos="0 0.45 0.69" size="0.01 0.13 0.09"/>
    <geom name="door_rail" class="desk" material="metal" pos="0 0.3075 0.605" size="0.34 0.012 0.005"/>

    <body name="door" pos="0.15 0.3075 0.69">
      <joint name="door" type="slide" axis="-1 0 0" range="0 0.27" damping="20" frictionloss="2" armature="0.5"/>
      <geom name="door_panel" class="object" material="panel" size="0.15 0.0075 0.078" mass="1"/>
      <geom name="door_handle" class="object" material="handle" pos="0 -0.0325 0.04" size="0.006 0.025 0.03" mass="0.05"/>
    </body>

    <!-- the drawer: pulled out towards the robot (-y) -->
    <body name="drawer" pos="0.28 0 0.51">
      <joint name="drawer" type="slide" axis="0 -1 0" range="0 0.16" damping="20" frictionloss="2" armature="0.5"/>
      <geom name="drawer_front" class="object" material="wood_dark" pos="0 -0.01 0" size="0.125 0.01 0.06" mass="0.5"/>
      <geom name="drawer_bottom" class="object" material="wood" pos="0 0.14 -0.055" size="0.12 0.14 0.005" mass="0.5"/>
      <geom name="drawer_side_l" class="object" material="wood" pos="-0.115 0.14 -0.01" size="0.005 0.14 0.04" mass="0.1"/>
      <geom name="drawer_side_r" class="object" material="wood" pos="0.115 0.14 -0.01" size="0.005 0.14 0.04" mass="0.1"/>
      <geom name="drawer_back" class="object" material="wood" pos="0 0.275 -0.01" size="0.12 0.005 0.04" mass="0.1"/>
      <!-- T handle: a stem to grasp and a cross bar that the fingers pull against -->
      <geom name="drawer_handle_stem" class="object" material="handle" pos="0 -0.055 0" size="0.007 0.035 0.012" mass="0.02"/>
      <geom name="drawer_handle_bar" class="object" material="handle" pos="0 -0.098 0" size="0.045 0.008 0.014" mass="0.02"/>
    </body>

    <!-- the switch: a knob sliding along +x on a rail on the desk -->
    <geom name="switch_rail" class="desk" material="metal" pos="-0.355 0.15 0.615" size="0.075 0.025 0.015"/>
    <body name="switch" pos="-0.40 0.15 0.655">
      <joint name="switch" type="slide" axis="1 0 0" range="0 0.09" damping="10" frictionloss="1.5" armature="0.3"/>
      <geom name="switch_knob" class="object" material="switch" size="0.008 0.016 0.025" mass="0.05"/>
    </body>

    <!-- the button: a spring-loaded cap on a housing -->
    <geom name="button_housing" class="desk" type="cylinder" material="metal" pos="0.12 0.12 0.61" size="0.035 0.01"/>
    <body name="button" pos="0.12 0.12 0.63">
      <joint name="button" type="slide" axis="0 0 -1" range="0 0.012" stiffness="400" springref="-0.003" damping="3" armature="0.1"/>
      <geom name="button_cap" class="object" type="cylinder" material="button" size="0.022 0.01" mass="0.05"/>
    </body>

    <!-- lights on the cabinet: the off shells are static, the lit shells are mocap bodies -->
    <geom name="lightbulb_base" class="marker" type="cylinder" material="metal" pos="-0.22 0.45 0.81" size="0.015 0.01"/>
    <geom name="lightbulb" class="marker" type="sphere" material="bulb_off" pos="-0.22 0.45 0.845" size="0.03"/>
    <body name="lightbulb_lit" mocap="true" pos="-0.22 0.45 -1.0">
      <geom name="lightbulb_lit" class="marker" type="sphere" material="bulb_on" size="0.032"/>
    </body>
    <geom name="led_base" class="marker" type="cylinder" material="metal" pos="0.22 0.45 0.805" size="0.02 0.005"/>
    <geom name="led" class="marker" type="sphere" material="led_off" pos="0.22 0.45 0.82" size="0.015"/>
    <body name="led_lit" mocap="true" pos="0.22 0.45 -1.0">
      <geom name="led_lit" class="marker" type="sphere" material="led_on" size="0.017"/>
    </body>

    <!-- the unsafe region of specs/calvin/region.spec: centre c, half-sizes h -->
    <geom name="unsafe_region" class="marker" type="box" material="unsafe" pos="-0.18 0.16 0.82" size="0.06 0.06 0.06"/>
  </worldbody>
</mujoco>
