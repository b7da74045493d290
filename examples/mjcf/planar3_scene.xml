<!--
  planar3 (robots/planar3/planar3.urdf) as a MuJoCo scene: the same three aluminium bars moving in
  the world x-z plane (joint axes -y), and a table whose top is the plane z = -0.3 m. The tool is a
  small sphere at the tip, 0.25 m beyond the wrist. Masses and inertias are the URDF's: pinforce
  checks them equal (pinforce.plants.mujoco_model) when it reads this file.
-->
<mujoco model="planar3_scene">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.0005" integrator="RK4" gravity="0 0 -9.81"/>

  <worldbody>
    <light name="sun" pos="0 -2 2" dir="0 1 -1"/>
    <geom name="floor" type="plane" size="2 2 0.01" pos="0 0 -1" rgba="0.8 0.8 0.8 1"/>
    <geom name="table" type="box" size="0.4 0.3 0.02" pos="0.6 0 -0.32" rgba="0.55 0.4 0.25 1"/>
    <geom name="pedestal" type="box" size="0.05 0.05 0.06" pos="0 0 -0.06" rgba="0.35 0.35 0.38 1"
          contype="0" conaffinity="0"/>

    <body name="link1">
      <joint name="shoulder" type="hinge" axis="0 -1 0" range="-1.5708 4.7124" actuatorfrcrange="-120 120"/>
      <inertial pos="0.2 0 0" mass="1.728" fullinertia="0.0004608 0.0232704 0.0232704 0 0 0"/>
      <geom name="link1" type="box" size="0.2 0.02 0.02" pos="0.2 0 0" rgba="0.95 0.45 0.05 1"
            contype="0" conaffinity="0" mass="0"/>
      <body name="link2" pos="0.4 0 0">
        <joint name="elbow" type="hinge" axis="0 -1 0" range="-3.1416 3.1416" actuatorfrcrange="-80 80"/>
        <inertial pos="0.175 0 0" mass="1.157625" fullinertia="0.00023634844 0.011935596 0.011935596 0 0 0"/>
        <geom name="link2" type="box" size="0.175 0.0175 0.0175" pos="0.175 0 0" rgba="0.1 0.35 0.85 1"
              contype="0" conaffinity="0" mass="0"/>
        <body name="link3" pos="0.35 0 0">
          <joint name="wrist" type="hinge" axis="0 -1 0" range="-3.1416 3.1416" actuatorfrcrange="-40 40"/>
          <inertial pos="0.125 0 0" mass="0.6075" fullinertia="0.000091125 0.003209625 0.003209625 0 0 0"/>
          <geom name="link3" type="box" size="0.125 0.015 0.015" pos="0.125 0 0" rgba="0.15 0.7 0.25 1"
                contype="0" conaffinity="0" mass="0"/>
          <body name="tip" pos="0.25 0 0">
            <geom name="tool" type="sphere" size="0.01" rgba="0.85 0.1 0.1 1" mass="0"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <actuator>
    <motor name="shoulder" joint="shoulder"/>
    <motor name="elbow" joint="elbow"/>
    <motor name="wrist" joint="wrist"/>
  </actuator>
</mujoco>
