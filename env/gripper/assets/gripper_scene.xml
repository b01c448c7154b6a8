<!-- The fixed part of the gripper scene (WTL paper appendix A.1): a table with four rim edges,
     a free-floating two-finger gripper driven through a weld to a mocap target, and two
     press-able buttons. The two kitchenware objects are added per object set by
     env/gripper/scene.py (MjSpec), as free bodies "object0" and "object1".
     Frame: x = left (-) / right (+) as the camera sees it, y = near (-) / far (+), z up;
     the table top is z = 0. -->
<mujoco model="wtl_gripper">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.005" integrator="implicitfast" cone="elliptic" impratio="5"/>
  <size memory="4M"/>
  <visual>
    <global offwidth="300" offheight="220"/>
    <!-- no multisampling, no shadow map: on a CPU (Mesa's software EGL) 4x multisampling
         made a frame ~2x slower, and an unused shadow map still cost every new rendering
         context its allocation (the light casts none, below) -->
    <quality offsamples="0" shadowsize="0"/>
    <headlight ambient="0.45 0.45 0.45" diffuse="0.5 0.5 0.5" specular="0.1 0.1 0.1"/>
  </visual>
  <default>
    <geom condim="4" friction="1 0.02 0.002" solref="0.01 1" solimp="0.95 0.99 0.001"/>
    <default class="rim">
      <geom type="box" rgba="0.45 0.3 0.2 1" size="0.4 0.01 0.01"/>
    </default>
    <default class="finger">
      <geom type="box" size="0.006 0.012 0.05" rgba="0.2 0.2 0.22 1" friction="1.2 0.05 0.005" mass="0.05"/>
      <joint type="slide" axis="1 0 0" range="0 0.06" damping="4" armature="0.01"/>
    </default>
    <default class="button">
      <joint type="slide" axis="0 0 1" range="-0.008 0" stiffness="300" damping="2" springref="0"/>
    </default>
  </default>
  <worldbody>
    <!-- no shadow: on a CPU (Mesa's software EGL) the shadow pass was most of a frame's
         render (the scene camera ~2x faster without it); the camera still sees the table,
         the gripper and each object's own shading -->
    <light pos="0 -0.3 1.2" dir="0 0.2 -1" directional="true" diffuse="0.5 0.5 0.5" castshadow="false"/>
    <camera name="scene" pos="0 -0.78 0.62" xyaxes="1 0 0 0 0.62 0.785" fovy="45"/>
    <geom name="floor" type="plane" size="2 2 0.1" pos="0 0 -0.75" rgba="0.35 0.35 0.38 1"/>
    <!-- priority: the table's own friction applies to what slides on it -->
    <geom name="table" type="box" size="0.4 0.3 0.02" pos="0 0 -0.02" rgba="0.82 0.75 0.62 1" priority="1" friction="0.7 0.02 0.002"/>
    <!-- rims: the table's four edges, the goals of pick and place -->
    <geom name="edge_near" class="rim" pos="0 -0.29 0.01"/>
    <geom name="edge_far" class="rim" pos="0 0.29 0.01"/>
    <geom name="edge_left" class="rim" pos="-0.39 0 0.01" size="0.01 0.28 0.01"/>
    <geom name="edge_right" class="rim" pos="0.39 0 0.01" size="0.01 0.28 0.01"/>
    <!-- the button panel; the buttons are placed (and swapped) by moving their mocap bases -->
    <body name="panel" mocap="true" pos="0 0.2 0">
      <geom name="panel" type="box" size="0.1 0.035 0.008" pos="0 0 0.008" rgba="0.3 0.3 0.32 1"/>
    </body>
    <body name="button0_base" mocap="true" pos="-0.05 0.2 0.016">
      <body name="button0">
        <joint name="button0" class="button"/>
        <geom name="button0" type="cylinder" size="0.022 0.008" pos="0 0 0.008" rgba="0.85 0.15 0.12 1" mass="0.02"/>
      </body>
    </body>
    <body name="button1_base" mocap="true" pos="0.05 0.2 0.016">
      <body name="button1">
        <joint name="button1" class="button"/>
        <geom name="button1" type="cylinder" size="0.022 0.008" pos="0 0 0.008" rgba="0.12 0.3 0.85 1" mass="0.02"/>
      </body>
    </body>
    <!-- the gripper: its frame is the tool centre point between the fingertips; identity
         orientation = fingers pointing down, closing along x -->
    <body name="gripper_target" mocap="true" pos="0 0 0.2"/>
    <body name="gripper" pos="0 0 0.2" gravcomp="1">
      <freejoint name="gripper"/>
      <geom name="palm" type="box" size="0.075 0.018 0.012" pos="0 0 0.107" rgba="0.25 0.25 0.28 1" mass="0.4"/>
      <geom name="wrist" type="cylinder" size="0.02 0.03" pos="0 0 0.149" rgba="0.6 0.6 0.62 1" mass="0.1"/>
      <body name="finger_left" pos="-0.012 0 0.045" gravcomp="1">
        <joint name="finger_left" class="finger" axis="-1 0 0"/>
        <geom name="finger_left" class="finger"/>
      </body>
      <body name="finger_right" pos="0.012 0 0.045" gravcomp="1">
        <joint name="finger_right" class="finger"/>
        <geom name="finger_right" class="finger"/>
      </body>
    </body>
  </worldbody>
  <contact>
    <exclude body1="finger_left" body2="finger_right"/>
  </contact>
  <equality>
    <weld name="grip" body1="gripper_target" body2="gripper" solref="0.02 1" solimp="0.9 0.95 0.001"/>
    <joint joint1="finger_left" joint2="finger_right" polycoef="0 1 0 0 0" solref="0.005 1"/>
  </equality>
  <actuator>
    <position name="fingers" joint="finger_left" kp="800" kv="30" ctrlrange="0 0.06" forcerange="-30 30"/>
  </actuator>
</mujoco>
