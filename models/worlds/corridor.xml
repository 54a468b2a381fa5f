<mujoco model="corridor">
  <!-- Corridor along x: 20 m long (x in [-10, 10]), 4 m wide between the inner wall faces
       (y in [-2, 2]), walls 1 m high and 0.1 m thick. See README.md. The custom numeric
       "usable_extent" below says the same to programs: robot starts and goals must lie in it. -->
  <compiler angle="radian" autolimits="true"/>

  <option integrator="implicitfast"/>

  <visual>
    <headlight ambient="0.4 0.4 0.4" diffuse="0.6 0.6 0.6"/>
  </visual>

  <default>
    <!-- contype 4: walls, touched by robot chassis only. -->
    <default class="wall">
      <geom type="box" contype="4" conaffinity="0" group="0" rgba="0.6 0.6 0.65 1"/>
    </default>
  </default>

  <!-- Where robot starts and goals make sense [m]: x_min x_max y_min y_max, between the walls
       (world/placement.py refuses a scenario that places one outside). -->
  <custom>
    <numeric name="usable_extent" data="-10 10 -2 2"/>
  </custom>

  <asset>
    <texture name="grid" type="2d" builtin="checker" rgb1="0.85 0.85 0.85" rgb2="0.75 0.75 0.75"
      width="512" height="512"/>
    <material name="floor" texture="grid" texrepeat="24 8"/>
  </asset>

  <worldbody>
    <light name="sun" pos="0 0 10" dir="0 0 -1" directional="true"/>
    <geom name="floor" type="plane" size="12 4 0.1" material="floor" contype="1" conaffinity="0"
      group="0"/>
    <geom name="wall_left" class="wall" size="10 0.05 0.5" pos="0 2.05 0.5"/>
    <geom name="wall_right" class="wall" size="10 0.05 0.5" pos="0 -2.05 0.5"/>
  </worldbody>
</mujoco>
