<!-- The LASA benchmark's world: a point in the plane, driven by two velocity servos.
     One length unit is one unit of the LASA handwriting data (positions run about -50 to 50;
     every demonstration ends at the goal, the origin). The physics step is not this file's:
     sim_mujoco::planar sets it to each shape's sampling period `dt`, so that one step is one
     sample of the data. The servos' gain over the point's mass (kv / mass = 200 /s) makes the
     point reach a commanded velocity within a time constant of 5 ms, about two samples. -->
<mujoco model="lasa-point">
  <compiler angle="radian"/>
  <option timestep="0.0025" gravity="0 0 0" integrator="implicitfast"/>
  <visual>
    <global offwidth="1280" offheight="1280"/>
    <headlight ambient="0.6 0.6 0.6" diffuse="0.4 0.4 0.4"/>
  </visual>
  <asset>
    <texture name="grid" type="2d" builtin="checker" width="512" height="512"
             rgb1="0.96 0.96 0.96" rgb2="0.90 0.90 0.90"/>
    <material name="grid" texture="grid" texrepeat="12 12"/>
  </asset>
  <worldbody>
    <geom name="floor" type="plane" size="70 70 0.1" pos="0 0 -1.5" material="grid"
          contype="0" conaffinity="0"/>
    <site name="goal" type="cylinder" size="1.2 0.05" pos="0 0 -1.4" rgba="0.1 0.6 0.2 1"/>
    <body name="point" pos="0 0 0">
      <joint name="x" type="slide" axis="1 0 0" limited="false" damping="0"/>
      <joint name="y" type="slide" axis="0 1 0" limited="false" damping="0"/>
      <geom name="point" type="sphere" size="1" mass="1" rgba="0.85 0.3 0.1 1"
            contype="0" conaffinity="0"/>
    </body>
  </worldbody>
  <actuator>
    <velocity name="vx" joint="x" kv="200" ctrllimited="false" forcelimited="false"/>
    <velocity name="vy" joint="y" kv="200" ctrllimited="false" forcelimited="false"/>
  </actuator>
  <sensor>
    <jointpos name="x" joint="x"/>
    <jointpos name="y" joint="y"/>
    <jointvel name="vx" joint="x"/>
    <jointvel name="vy" joint="y"/>
  </sensor>
</mujoco>
