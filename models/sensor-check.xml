<!-- Smallest model that exercises the two sensor kinds the worlds rely on: a touch site on a
     fixed pad and a rangefinder looking up from the pad at a probe that a position actuator
     lowers onto it. crates/sim-mujoco/tests/sensor_check.rs drives it. -->
<mujoco model="sensor-check">
  <option timestep="0.002" integrator="implicitfast"/>
  <worldbody>
    <light pos="0 0 1"/>
    <geom name="floor" type="plane" size="0.5 0.5 0.01"/>
    <body name="pad" pos="0 0 0.05">
      <geom name="pad" type="box" size="0.05 0.05 0.02" rgba="0.2 0.6 0.2 1"/>
      <!-- The touch zone straddles the pad's top face so contact points on it fall inside. -->
      <site name="pad_touch" type="box" pos="0 0 0.02" size="0.05 0.05 0.004" rgba="1 0 0 0.3"/>
      <!-- Offset sideways so the ray misses the pad's own geom at the start; the rangefinder
           ignores its own body anyway. Rays leave along the site's +z axis (straight up). -->
      <site name="pad_eye" pos="0.03 0 0.021" size="0.003"/>
    </body>
    <body name="probe" pos="0.03 0 0.4">
      <joint name="probe_z" type="slide" axis="0 0 1" range="-0.4 0.1" damping="5"/>
      <geom name="probe" type="sphere" size="0.015" mass="0.1" rgba="0.8 0.3 0.2 1"/>
    </body>
  </worldbody>
  <actuator>
    <position name="probe_z" joint="probe_z" kp="200" forcerange="-20 20"/>
  </actuator>
  <sensor>
    <touch name="pad_touch" site="pad_touch"/>
    <rangefinder name="pad_eye" site="pad_eye"/>
  </sensor>
</mujoco>
