<!--
  A 7-DoF arm in the layout of the KUKA LBR iiwa 14 R820, in primitive geometry, with a suction
  cup at the flange. At zero configuration the chain stands straight up; the joint axes
  alternate z-y-z-y-z-y-z. Base to shoulder (joint 2) 0.36 m, shoulder to elbow (joint 4)
  0.42 m, elbow to wrist (joint 6) 0.40 m, wrist to flange 0.126 m (the flange is 1.306 m above
  the base). Link masses and joint limits follow the manufacturer's data (as in
  mujoco_menagerie's kuka_iiwa_14); torque limits are the iiwa 14's.

  The base stands on a mobile platform with a lift: three slide joints (x, y, z, in metres from
  where the platform is built, which is where it parks) under stiff position servos. disasm places it in front of the pile before each pull, or drives it
  there (`disasm unload`). Arm geoms collide with the pile (contype 2, conaffinity 1) but not with
  each other, so an arm that brushed a block would show up as a contact.
  Load it alone with the MuJoCo viewer: python -m mujoco.viewer, then mjcf=assets/iiwa14.xml
-->
<mujoco model="iiwa14">
  <compiler angle="degree" autolimits="true"/>
  <option integrator="implicitfast"/>
  <default>
    <default class="arm">
      <joint damping="2" armature="0.1"/>
      <geom type="capsule" contype="2" conaffinity="1" rgba="0.93 0.48 0.16 1"/>
      <position kp="3000" kv="300"/>
    </default>
  </default>
  <worldbody>
    <body name="arm/platform" childclass="arm" gravcomp="1">
      <joint name="arm/platform_x" type="slide" axis="1 0 0" damping="0" armature="0"/>
      <joint name="arm/platform_y" type="slide" axis="0 1 0" damping="0" armature="0"/>
      <joint name="arm/platform_z" type="slide" axis="0 0 1" damping="0" armature="0"/>
      <geom name="arm/platform" type="box" size="0.25 0.25 0.03" pos="0 0 -0.03" mass="100"
            contype="0" conaffinity="0" rgba="0.35 0.35 0.4 1"/>
    <body name="arm/base" gravcomp="1">
      <geom name="arm/base" type="cylinder" size="0.11 0.0787" pos="0 0 0.0787" mass="5"
            rgba="0.25 0.25 0.28 1"/>
      <body name="arm/link1" pos="0 0 0.1575" gravcomp="1">
        <joint name="arm/joint1" axis="0 0 1" range="-170 170"/>
        <geom name="arm/link1" fromto="0 0 0.03 0 0 0.2025" size="0.07" mass="5.76"/>
        <body name="arm/link2" pos="0 0 0.2025" gravcomp="1">
          <joint name="arm/joint2" axis="0 1 0" range="-120 120"/>
          <geom name="arm/link2" fromto="0 0 0 0 0 0.2045" size="0.07" mass="6.35"/>
          <body name="arm/link3" pos="0 0 0.2045" gravcomp="1">
            <joint name="arm/joint3" axis="0 0 1" range="-170 170"/>
            <geom name="arm/link3" fromto="0 0 0 0 0 0.2155" size="0.06" mass="3.5"/>
            <body name="arm/link4" pos="0 0 0.2155" gravcomp="1">
              <joint name="arm/joint4" axis="0 1 0" range="-120 120"/>
              <geom name="arm/link4" fromto="0 0 0 0 0 0.1845" size="0.06" mass="3.5"/>
              <body name="arm/link5" pos="0 0 0.1845" gravcomp="1">
                <joint name="arm/joint5" axis="0 0 1" range="-170 170"/>
                <geom name="arm/link5" fromto="0 0 0 0 0 0.2155" size="0.05" mass="3.5"/>
                <body name="arm/link6" pos="0 0 0.2155" gravcomp="1">
                  <joint name="arm/joint6" axis="0 1 0" range="-120 120"/>
                  <geom name="arm/link6" fromto="0 0 0 0 0 0.081" size="0.05" mass="1.8"/>
                  <body name="arm/link7" pos="0 0 0.081" gravcomp="1">
                    <joint name="arm/joint7" axis="0 0 1" range="-175 175"/>
                    <geom name="arm/link7" type="cylinder" size="0.04 0.0225" pos="0 0 0.0225"
                          mass="1.2" rgba="0.25 0.25 0.28 1"/>
                    <body name="arm/cup" pos="0 0 0.045" gravcomp="1">
                      <geom name="arm/cup" type="cylinder" size="0.03 0.02" pos="0 0 0.02"
                            mass="0.2" rgba="0.1 0.1 0.1 1"/>
                      <site name="arm/cup_face" pos="0 0 0.04" size="0.005" rgba="1 0 0 1"/>
                    </body>
                  </body>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
    </body>
  </worldbody>
  <actuator>  <!-- ctrlrange in radians: compiler angle="degree" does not convert it -->
    <!-- the platform: stiff enough that a pull's reaction moves it by well under a millimetre -->
    <position name="arm/platform_x" joint="arm/platform_x" kp="1000000" kv="40000" ctrlrange="-1000 1000"/>
    <position name="arm/platform_y" joint="arm/platform_y" kp="1000000" kv="40000" ctrlrange="-1000 1000"/>
    <position name="arm/platform_z" joint="arm/platform_z" kp="1000000" kv="40000" ctrlrange="0 1.5"/>
    <position name="arm/joint1" joint="arm/joint1" class="arm" forcerange="-320 320" ctrlrange="-2.96706 2.96706"/>
    <position name="arm/joint2" joint="arm/joint2" class="arm" forcerange="-320 320" ctrlrange="-2.09440 2.09440"/>
    <position name="arm/joint3" joint="arm/joint3" class="arm" forcerange="-176 176" ctrlrange="-2.96706 2.96706"/>
    <position name="arm/joint4" joint="arm/joint4" class="arm" forcerange="-176 176" ctrlrange="-2.09440 2.09440"/>
    <position name="arm/joint5" joint="arm/joint5" class="arm" forcerange="-110 110" ctrlrange="-2.96706 2.96706" kp="1500" kv="100"/>
    <position name="arm/joint6" joint="arm/joint6" class="arm" forcerange="-40 40" ctrlrange="-2.09440 2.09440" kp="800" kv="50"/>
    <position name="arm/joint7" joint="arm/joint7" class="arm" forcerange="-40 40" ctrlrange="-3.05433 3.05433" kp="800" kv="50"/>
  </actuator>
</mujoco>
