<!-- zero2robot's pendulum: one rigid pole on a hinge, driven by a torque-limited motor.

     Written for chapter 2.2. The motor's 2 N m cannot hold the pole level against gravity
     (m g l/2 = 1 kg * 9.81 m/s^2 * 0.5 m = 4.9 N m), so lifting it from hanging takes a
     few swings that pump energy in: a swing-up, then a balance at the top.
     Angles are radians; the hinge angle is 0 with the pole pointing straight up. -->
<mujoco model="zero2robot-pendulum">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.01" gravity="0 0 -9.81" integrator="implicitfast"/>

  <visual>
    <global offwidth="640" offheight="480"/>
  </visual>

  <asset>
    <texture name="grid" type="2d" builtin="checker" rgb1="0.2 0.3 0.4" rgb2="0.1 0.15 0.2"
             width="512" height="512"/>
    <material name="grid" texture="grid" texrepeat="4 4" reflectance="0.1"/>
  </asset>

  <worldbody>
    <light name="key" pos="0 -2 3" dir="0 0.6 -1"/>
    <geom name="floor" type="plane" pos="0 0 -1.3" size="2 2 0.05" material="grid"/>
    <geom name="mount" type="cylinder" pos="0 0.03 0" euler="1.5708 0 0" size="0.06 0.03"
          rgba="0.35 0.35 0.38 1" contype="0" conaffinity="0"/>
    <body name="pole" pos="0 0 0">
      <!-- y-axis hinge: a positive angle tips the pole's tip towards +x. -->
      <joint name="hinge" type="hinge" axis="0 1 0" damping="0.05"/>
      <geom name="pole" type="capsule" fromto="0 0 0 0 0 1" size="0.035" mass="1"
            rgba="0.85 0.45 0.2 1" contype="0" conaffinity="0"/>
      <site name="tip" pos="0 0 1" size="0.02"/>
    </body>
  </worldbody>

  <actuator>
    <motor name="torque" joint="hinge" gear="2" ctrlrange="-1 1"/>
  </actuator>
</mujoco>
