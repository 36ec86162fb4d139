<!-- vild Ant: quadruped on a free joint, a physical equivalent of gym 0.10.5's Ant-v2 model
     (numbers: spec environments.md §7.2). qpos = free joint (7) then hip_1 ankle_1 ... hip_4 ankle_4;
     ctrl order differs from joint order: hip_4 ankle_4 hip_1 ankle_1 hip_2 ankle_2 hip_3 ankle_3. -->
<mujoco model="vild_ant">
  <compiler angle="degree" coordinate="local" inertiafromgeom="true"/>
  <option timestep="0.01" integrator="RK4"/>
  <default>
    <joint limited="true" armature="1" damping="1"/>
    <geom contype="1" conaffinity="0" condim="3" density="5" friction="1 0.5 0.5" margin="0.01"/>
    <default class="leg">
      <geom type="capsule" size="0.08"/>
    </default>
    <default class="hip">
      <joint type="hinge" axis="0 0 1" range="-30 30"/>
    </default>
    <motor ctrllimited="true" ctrlrange="-1 1" gear="150"/>
  </default>
  <worldbody>
    <geom name="floor" type="plane" size="40 40 40" conaffinity="1"/>
    <body name="torso" pos="0 0 0.75">
      <geom name="torso_geom" type="sphere" size="0.25"/>
      <joint name="root" type="free" limited="false" armature="0" damping="0" margin="0.01"/>
      <body name="front_left_leg">
        <geom class="leg" name="aux_1_geom" fromto="0 0 0 0.2 0.2 0"/>
        <body name="aux_1" pos="0.2 0.2 0">
          <joint class="hip" name="hip_1"/>
          <geom class="leg" name="left_leg_geom" fromto="0 0 0 0.2 0.2 0"/>
          <body name="front_left_foot" pos="0.2 0.2 0">
            <joint name="ankle_1" type="hinge" axis="-1 1 0" range="30 70"/>
            <geom class="leg" name="left_ankle_geom" fromto="0 0 0 0.4 0.4 0"/>
          </body>
        </body>
      </body>
      <body name="front_right_leg">
        <geom class="leg" name="aux_2_geom" fromto="0 0 0 -0.2 0.2 0"/>
        <body name="aux_2" pos="-0.2 0.2 0">
          <joint class="hip" name="hip_2"/>
          <geom class="leg" name="right_leg_geom" fromto="0 0 0 -0.2 0.2 0"/>
          <body name="front_right_foot" pos="-0.2 0.2 0">
            <joint name="ankle_2" type="hinge" axis="1 1 0" range="-70 -30"/>
            <geom class="leg" name="right_ankle_geom" fromto="0 0 0 -0.4 0.4 0"/>
          </body>
        </body>
      </body>
      <body name="back_leg">
        <geom class="leg" name="aux_3_geom" fromto="0 0 0 -0.2 -0.2 0"/>
        <body name="aux_3" pos="-0.2 -0.2 0">
          <joint class="hip" name="hip_3"/>
          <geom class="leg" name="back_leg_geom" fromto="0 0 0 -0.2 -0.2 0"/>
          <body name="back_left_foot" pos="-0.2 -0.2 0">
            <joint name="ankle_3" type="hinge" axis="-1 1 0" range="-70 -30"/>
            <geom class="leg" name="third_ankle_geom" fromto="0 0 0 -0.4 -0.4 0"/>
          </body>
        </body>
      </body>
      <body name="right_back_leg">
        <geom class="leg" name="aux_4_geom" fromto="0 0 0 0.2 -0.2 0"/>
        <body name="aux_4" pos="0.2 -0.2 0">
          <joint class="hip" name="hip_4"/>
          <geom class="leg" name="rightback_leg_geom" fromto="0 0 0 0.2 -0.2 0"/>
          <body name="back_right_foot" pos="0.2 -0.2 0">
            <joint name="ankle_4" type="hinge" axis="1 1 0" range="30 70"/>
            <geom class="leg" name="fourth_ankle_geom" fromto="0 0 0 0.4 -0.4 0"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor joint="hip_4"/>
    <motor joint="ankle_4"/>
    <motor joint="hip_1"/>
    <motor joint="ankle_1"/>
    <motor joint="hip_2"/>
    <motor joint="ankle_2"/>
    <motor joint="hip_3"/>
    <motor joint="ankle_3"/>
  </actuator>
</mujoco>
