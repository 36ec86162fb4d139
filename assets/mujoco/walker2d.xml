<!-- vild Walker2d: planar biped, a physical equivalent of gym 0.10.5's Walker2d-v2 model
     (numbers: spec environments.md §7.3), written in local coordinates (gym's file uses global ones).
     qpos = rootx rootz(ref 1.25) rooty thigh leg foot thigh_left leg_left foot_left. The two feet have
     different friction (right 0.9, left 1.9), as in gym v2. -->
<mujoco model="vild_walker2d">
  <compiler angle="degree" coordinate="local" inertiafromgeom="true"/>
  <option timestep="0.002" integrator="RK4"/>
  <default>
    <joint limited="true" armature="0.01" damping="0.1"/>
    <geom contype="1" conaffinity="0" condim="3" density="1000" friction="0.7 0.1 0.1"/>
    <motor ctrllimited="true" ctrlrange="-1 1" gear="100"/>
    <default class="root">
      <joint limited="false" armature="0" damping="0" stiffness="0"/>
    </default>
    <default class="limb">
      <geom type="capsule" friction="0.9 0.1 0.1"/>
      <joint type="hinge" axis="0 -1 0"/>
    </default>
  </default>
  <worldbody>
    <geom name="floor" type="plane" size="40 40 40" conaffinity="1"/>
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
          <body name="foot" pos="0.2 0 -0.35">
            <joint class="limb" name="foot_joint" pos="-0.2 0 0.1" range="-45 45"/>
            <geom class="limb" name="foot_geom" size="0.06" fromto="-0.2 0 0.1 0 0 0.1"/>
          </body>
        </body>
      </body>
      <body name="thigh_left" pos="0 0 -0.2">
        <joint class="limb" name="thigh_left_joint" range="-150 0"/>
        <geom class="limb" name="thigh_left_geom" size="0.05" fromto="0 0 0 0 0 -0.45"/>
        <body name="leg_left" pos="0 0 -0.7">
          <joint class="limb" name="leg_left_joint" pos="0 0 0.25" range="-150 0"/>
          <geom class="limb" name="leg_left_geom" size="0.04" fromto="0 0 0.25 0 0 -0.25"/>
          <body name="foot_left" pos="0.2 0 -0.35">
            <joint class="limb" name="foot_left_joint" pos="-0.2 0 0.1" range="-45 45"/>
            <geom class="limb" name="foot_left_geom" size="0.06" fromto="-0.2 0 0.1 0 0 0.1" friction="1.9 0.1 0.1"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor joint="thigh_joint"/>
    <motor joint="leg_joint"/>
    <motor joint="foot_joint"/>
    <motor joint="thigh_left_joint"/>
    <motor joint="leg_left_joint"/>
    <motor joint="foot_left_joint"/>
  </actuator>
</mujoco>
