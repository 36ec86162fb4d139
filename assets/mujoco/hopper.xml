<!-- vild Hopper: planar one-legged hopper, a physical equivalent of gym 0.10.5's Hopper-v2 model
     (numbers: spec environments.md §7.4), written in local coordinates (gym's file uses global ones).
     qpos = rootx rootz(ref 1.25) rooty thigh leg foot. Body parts may touch each other (conaffinity 1);
     body contacts are frictionless (condim 1) except against the floor (condim 3). -->
<mujoco model="vild_hopper">
  <compiler angle="degree" coordinate="local" inertiafromgeom="true"/>
  <option timestep="0.002" integrator="RK4"/>
  <default>
    <joint limited="true" armature="1" damping="1"/>
    <geom contype="1" conaffinity="1" condim="1" margin="0.001" solref="0.02 1" solimp="0.8 0.8 0.01"/>
    <motor ctrllimited="true" ctrlrange="-1 1" gear="200"/>
    <default class="root">
      <joint limited="false" armature="0" damping="0" stiffness="0"/>
    </default>
    <default class="limb">
      <geom type="capsule" friction="0.9 0.005 0.0001"/>
      <joint type="hinge" axis="0 -1 0"/>
    </default>
  </default>
  <worldbody>
    <geom name="floor" type="plane" size="20 20 0.125" condim="3"/>
    <body name="torso" pos="0 0 1.25">
      <joint class="root" name="rootx" type="slide" axis="1 0 0" pos="0 0 -1.25"/>
      <joint class="root" name="rootz" type="slide" axis="0 0 1" pos="0 0 -1.25" ref="1.25"/>
      <joint class="root" name="rooty" type="hinge" axis="0 1 0"/>
      <geom class="limb" name="torso_geom" size="0.05" fromto="0 0 0.2 0 0 -0.2"/>
      <body name="thigh" pos="0 0 -0.2">
        <joint class="limb" name="thigh_joint" range="-150 0"/>
        <geom class="limb" name="thigh_geom" size="0.05" fromto="0 0 0 0 0 -0.45"/>
        <body name="leg" pos="0 0 -0.7">
          <joint class="limb" name="leg_joint" pos="0 0 0.25" range="-150 0"/>
          <geom class="limb" name="leg_geom" size="0.04" fromto="0 0 0.25 0 0 -0.25"/>
          <body name="foot" pos="0.13 0 -0.35">
            <joint class="limb" name="foot_joint" pos="-0.13 0 0.1" range="-45 45"/>
            <geom class="limb" name="foot_geom" size="0.06" fromto="-0.26 0 0.1 0.13 0 0.1" friction="2 0.005 0.0001"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor joint="thigh_joint"/>
    <motor joint="leg_joint"/>
    <motor joint="foot_joint"/>
  </actuator>
</mujoco>
