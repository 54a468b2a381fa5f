<mujoco model="diffdrive">
  <!-- Small indoor differential-drive robot: see README.md for dimensions, units and limits. -->
  <compiler angle="radian" autolimits="true"/>

  <option integrator="implicitfast"/>

  <default>
    <default class="diffdrive">
      <default class="visual">
        <geom group="2" contype="0" conaffinity="0" density="0"/>
      </default>
      <default class="collision">
        <geom group="3"/>
        <!-- Chassis: collides with other chassis (2), walls (4) and humans (8), not the floor. -->
        <default class="chassis">
          <geom type="cylinder" contype="2" conaffinity="14"/>
        </default>
        <!-- Wheels and caster touch only the floor (contype 1). -->
        <default class="wheel">
          <geom type="ellipsoid" size="0.05 0.05 0.015" zaxis="0 1 0" contype="0" conaffinity="1"
            condim="3" friction="1.0 0.005 0.0001" mass="0.3"/>
        </default>
        <!-- Ball caster: frictionless sphere; priority makes its condim win over the floor's. -->
        <default class="caster">
          <geom type="sphere" size="0.02" contype="0" conaffinity="1" condim="1" priority="1"/>
        </default>
      </default>
      <default class="wheel_joint">
        <joint type="hinge" axis="0 1 0" damping="0.001" armature="0.0005"/>
      </default>
      <default class="wheel_motor">
        <velocity kv="0.6" ctrlrange="-24 24" forcerange="-0.6 0.6"/>
      </default>
    </default>
  </default>

  <worldbody>
    <!-- Body frame at the wheel-axle midpoint, 0.05 m (the wheel radius) above the floor. -->
    <body name="chassis" pos="0 0 0.05" childclass="diffdrive">
      <freejoint name="root"/>
      <!-- Explicit inertial (chassis, caster and electronics; geom masses are not added):
           centre of mass 4 cm behind the axle keeps weight on the caster when braking. -->
      <inertial pos="-0.04 0 0.03" mass="6" diaginertia="0.065 0.065 0.12"/>
      <geom name="chassis" class="chassis" size="0.2 0.05" pos="0 0 0.03"/>
      <geom name="caster" class="caster" pos="-0.15 0 -0.03"/>
      <geom name="chassis_visual" class="visual" type="cylinder" size="0.2 0.05" pos="0 0 0.03"
        rgba="0.2 0.4 0.8 1"/>
      <geom name="heading_visual" class="visual" type="box" size="0.06 0.02 0.005"
        pos="0.12 0 0.085" rgba="1 1 1 1"/>
      <geom name="caster_visual" class="visual" type="sphere" size="0.02" pos="-0.15 0 -0.03"
        rgba="0.3 0.3 0.3 1"/>
      <site name="base" pos="0 0 0" size="0.01"/>
      <!-- The planar range sensor's origin (robot.toml [scan]): 0.11 m above the floor, inside
           its own chassis (which a scan excludes) and above its wheels (0.10 m), so it sees other
           robots' chassis (0.03-0.13 m) as well as walls and humans. -->
      <site name="lidar" pos="0 0 0.06" size="0.02" group="4"/>
      <body name="left_wheel" pos="0 0.17 0">
        <joint name="left_wheel" class="wheel_joint"/>
        <geom name="left_wheel" class="wheel"/>
        <geom name="left_wheel_visual" class="visual" type="cylinder" size="0.05 0.015"
          zaxis="0 1 0" rgba="0.1 0.1 0.1 1"/>
      </body>
      <body name="right_wheel" pos="0 -0.17 0">
        <joint name="right_wheel" class="wheel_joint"/>
        <geom name="right_wheel" class="wheel"/>
        <geom name="right_wheel_visual" class="visual" type="cylinder" size="0.05 0.015"
          zaxis="0 1 0" rgba="0.1 0.1 0.1 1"/>
      </body>
    </body>
  </worldbody>

  <actuator>
    <!-- ctrl = wheel angular velocity [rad/s]; positive drives the robot forward. -->
    <velocity name="left_wheel" class="wheel_motor" joint="left_wheel"/>
    <velocity name="right_wheel" class="wheel_motor" joint="right_wheel"/>
  </actuator>

  <sensor>
    <framepos name="pos" objtype="site" objname="base"/>
    <framexaxis name="xaxis" objtype="site" objname="base"/>
    <velocimeter name="vel" site="base"/>
    <gyro name="gyro" site="base"/>
    <!-- Number of contacts on the chassis (walls, robots, humans): a cheap per-step "anything
         touching?" flag for the collision monitor. -->
    <contact name="touch" geom1="chassis" num="1" data="found"/>
  </sensor>
</mujoco>
