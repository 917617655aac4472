<!-- zero2robot quadruped: a torso on four two-joint legs that swing in the sagittal (x-z) plane.
     Side-on readable: every joint axis is +y, so the whole body reads as a drawing in x-z.
     Sizes in metres, masses from density (kg/m^3), angles in radians.
     Kept to MJCF features of MuJoCo 4.1, the one version Python and the browser both run. -->
<mujoco model="zero2robot_quadruped">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.005" integrator="Euler"/>

  <default>
    <joint type="hinge" axis="0 1 0" range="-1.6 1.6" damping="0.5" armature="0.01"/>
    <geom type="capsule" friction="1.0 0.02 0.002" condim="3" density="800"/>
    <!-- nsample: 16 physics steps (4 control steps) of past targets, so a latency can be
         given to every servo at run time (actuator_delay, zero-order hold); 0 by default -->
    <position kp="40" kv="1.0" ctrlrange="-1.6 1.6" forcerange="-15 15" nsample="16" interp="zoh"/>
    <default class="thigh">
      <geom size="0.025" fromto="0 0 0 0 0 -0.16" rgba="0.85 0.55 0.25 1"/>
    </default>
    <default class="shin">
      <geom size="0.02" fromto="0 0 0 0 0 -0.16" rgba="0.30 0.30 0.35 1"/>
    </default>
    <default class="foot">
      <geom type="sphere" size="0.03" pos="0 0 -0.16" rgba="0.15 0.15 0.15 1"/>
    </default>
  </default>

  <worldbody>
    <light pos="0 -2 3" dir="0 0.6 -1"/>
    <!-- priority: the floor's friction, not the larger of the two, rules every foot's
         contact, so a slippery floor is the floor's friction alone -->
    <geom name="floor" type="plane" size="0 0 0.1" priority="1" rgba="0.9 0.9 0.88 1"/>

    <body name="torso" pos="0 0 0.30">
      <freejoint name="root"/>
      <geom name="torso" type="capsule" fromto="-0.20 0 0 0.20 0 0" size="0.05" density="1000" rgba="0.20 0.45 0.75 1"/>

      <body name="FL_thigh" pos="0.18 0.09 0">
        <joint name="FL_hip"/>
        <geom name="FL_thigh" class="thigh"/>
        <body name="FL_shin" pos="0 0 -0.16">
          <joint name="FL_knee"/>
          <geom name="FL_shin" class="shin"/>
          <geom name="FL_foot" class="foot"/>
          <site name="FL_foot" pos="0 0 -0.16" size="0.035"/>
        </body>
      </body>
      <body name="FR_thigh" pos="0.18 -0.09 0">
        <joint name="FR_hip"/>
        <geom name="FR_thigh" class="thigh"/>
        <body name="FR_shin" pos="0 0 -0.16">
          <joint name="FR_knee"/>
          <geom name="FR_shin" class="shin"/>
          <geom name="FR_foot" class="foot"/>
          <site name="FR_foot" pos="0 0 -0.16" size="0.035"/>
        </body>
      </body>
      <body name="HL_thigh" pos="-0.18 0.09 0">
        <joint name="HL_hip"/>
        <geom name="HL_thigh" class="thigh"/>
        <body name="HL_shin" pos="0 0 -0.16">
          <joint name="HL_knee"/>
          <geom name="HL_shin" class="shin"/>
          <geom name="HL_foot" class="foot"/>
          <site name="HL_foot" pos="0 0 -0.16" size="0.035"/>
        </body>
      </body>
      <body name="HR_thigh" pos="-0.18 -0.09 0">
        <joint name="HR_hip"/>
        <geom name="HR_thigh" class="thigh"/>
        <body name="HR_shin" pos="0 0 -0.16">
          <joint name="HR_knee"/>
          <geom name="HR_shin" class="shin"/>
          <geom name="HR_foot" class="foot"/>
          <site name="HR_foot" pos="0 0 -0.16" size="0.035"/>
        </body>
      </body>
    </body>
  </worldbody>

  <contact>
    <exclude body1="torso" body2="FL_thigh"/>
    <exclude body1="torso" body2="FR_thigh"/>
    <exclude body1="torso" body2="HL_thigh"/>
    <exclude body1="torso" body2="HR_thigh"/>
  </contact>

  <actuator>
    <position name="FL_hip" joint="FL_hip"/>
    <position name="FL_knee" joint="FL_knee"/>
    <position name="FR_hip" joint="FR_hip"/>
    <position name="FR_knee" joint="FR_knee"/>
    <position name="HL_hip" joint="HL_hip"/>
    <position name="HL_knee" joint="HL_knee"/>
    <position name="HR_hip" joint="HR_hip"/>
    <position name="HR_knee" joint="HR_knee"/>
  </actuator>

  <sensor>
    <touch name="FL_touch" site="FL_foot"/>
    <touch name="FR_touch" site="FR_foot"/>
    <touch name="HL_touch" site="HL_foot"/>
    <touch name="HR_touch" site="HR_foot"/>
  </sensor>
</mujoco>
