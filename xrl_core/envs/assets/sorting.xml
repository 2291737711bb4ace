<!-- The object-sorting scene (Cruz et al., 2021, section 4.2): an arm with a suction pad over
     three tables. Everything the code reads is named. Kept cheap to render on the CPU:
     no shadows, no multisampling, a 64x64 offscreen buffer. -->
<mujoco model="object_sorting">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.005" integrator="implicitfast" gravity="0 0 -9.81"/>

  <visual>
    <quality shadowsize="0" offsamples="0"/>
    <global offwidth="64" offheight="64"/>
    <headlight ambient="0.35 0.35 0.35" diffuse="0.4 0.4 0.4" specular="0 0 0"/>
  </visual>

  <default>
    <joint damping="1" armature="0.02"/>
    <position kp="1500" kv="25"/>
    <default class="arm">
      <geom contype="0" conaffinity="0" rgba="0.95 0.75 0.15 1" density="300"/>
    </default>
    <default class="object">
      <geom contype="1" conaffinity="1" friction="1 0.01 0.001" mass="0.05" condim="4"/>
    </default>
  </default>

  <worldbody>
    <light name="top" pos="0 0.2 2.0" dir="0 0 -1" directional="true" diffuse="0.4 0.4 0.4"/>
    <geom name="floor" type="plane" size="2 2 0.1" rgba="0.22 0.24 0.26 1"/>

    <!-- Tables: the centre one holds the objects at the start; cubes go left, cylinders right. -->
    <geom name="table_left" type="box" pos="-0.35 0.25 0.15" size="0.14 0.14 0.15"
          rgba="0.85 0.62 0.62 1"/>
    <geom name="table_centre" type="box" pos="0 0.25 0.15" size="0.14 0.14 0.15"
          rgba="0.75 0.75 0.75 1"/>
    <geom name="table_right" type="box" pos="0.35 0.25 0.15" size="0.14 0.14 0.15"
          rgba="0.6 0.68 0.9 1"/>

    <camera name="overhead" pos="0 0.18 1.35" xyaxes="1 0 0 0 1 0" fovy="56"/>

    <!-- The arm: base yaw, shoulder and elbow pitch, wrist pitch; the pad points down. -->
    <body name="base" pos="0 -0.22 0" childclass="arm" gravcomp="1">
      <geom name="pedestal" type="cylinder" pos="0 0 0.24" size="0.06 0.24"
            rgba="0.3 0.3 0.32 1"/>
      <body name="turret" pos="0 0 0.5" gravcomp="1">
        <joint name="yaw" type="hinge" axis="0 0 1" range="-2.2 2.2"/>
        <geom name="turret" type="sphere" size="0.055"/>
        <body name="upper_arm" gravcomp="1">
          <joint name="shoulder" type="hinge" axis="1 0 0" range="-2.5 2.5"/>
          <geom name="upper_arm" type="capsule" fromto="0 0 0 0 0.4 0" size="0.025"/>
          <body name="forearm" pos="0 0.4 0" gravcomp="1">
            <joint name="elbow" type="hinge" axis="1 0 0" range="-2.8 2.8"/>
            <geom name="forearm" type="capsule" fromto="0 0 0 0 0.4 0" size="0.02"/>
            <body name="wrist" pos="0 0.4 0" gravcomp="1">
              <joint name="wrist" type="hinge" axis="1 0 0" range="-3 3"/>
              <geom name="wrist" type="capsule" fromto="0 0 0 0 0 -0.07" size="0.015"/>
              <body name="pad" pos="0 0 -0.08" gravcomp="1">
                <geom name="pad" type="cylinder" size="0.022 0.008" rgba="0.1 0.1 0.1 1"/>
                <site name="suction" pos="0 0 -0.009" size="0.005"/>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>

    <!-- Six objects, two classes; reset() places them at random on the centre table. -->
    <body name="obj0" pos="-0.06 0.2 0.33"><freejoint name="obj0"/>
      <geom name="obj0" class="object" type="box" size="0.03 0.03 0.03" rgba="0.9 0.1 0.1 1"/></body>
    <body name="obj1" pos="0 0.2 0.33"><freejoint name="obj1"/>
      <geom name="obj1" class="object" type="box" size="0.03 0.03 0.03" rgba="0.9 0.1 0.1 1"/></body>
    <body name="obj2" pos="0.06 0.2 0.33"><freejoint name="obj2"/>
      <geom name="obj2" class="object" type="box" size="0.03 0.03 0.03" rgba="0.9 0.1 0.1 1"/></body>
    <body name="obj3" pos="-0.06 0.3 0.33"><freejoint name="obj3"/>
      <geom name="obj3" class="object" type="cylinder" size="0.03 0.03" rgba="0.1 0.3 0.95 1"/></body>
    <body name="obj4" pos="0 0.3 0.33"><freejoint name="obj4"/>
      <geom name="obj4" class="object" type="cylinder" size="0.03 0.03" rgba="0.1 0.3 0.95 1"/></body>
    <body name="obj5" pos="0.06 0.3 0.33"><freejoint name="obj5"/>
      <geom name="obj5" class="object" type="cylinder" size="0.03 0.03" rgba="0.1 0.3 0.95 1"/></body>
  </worldbody>

  <equality>
    <!-- Suction: one weld per object, switched on by grab and off by drop. -->
    <weld name="suction_obj0" body1="pad" body2="obj0" active="false" solref="0.01 1" solimp="0.95 0.99 0.001"/>
    <weld name="suction_obj1" body1="pad" body2="obj1" active="false" solref="0.01 1" solimp="0.95 0.99 0.001"/>
    <weld name="suction_obj2" body1="pad" body2="obj2" active="false" solref="0.01 1" solimp="0.95 0.99 0.001"/>
    <weld name="suction_obj3" body1="pad" body2="obj3" active="false" solref="0.01 1" solimp="0.95 0.99 0.001"/>
    <weld name="suction_obj4" body1="pad" body2="obj4" active="false" solref="0.01 1" solimp="0.95 0.99 0.001"/>
    <weld name="suction_obj5" body1="pad" body2="obj5" active="false" solref="0.01 1" solimp="0.95 0.99 0.001"/>
  </equality>

  <actuator>
    <position name="yaw" joint="yaw" ctrlrange="-2.2 2.2"/>
    <position name="shoulder" joint="shoulder" ctrlrange="-2.5 2.5"/>
    <position name="elbow" joint="elbow" ctrlrange="-2.8 2.8"/>
    <position name="wrist" joint="wrist" ctrlrange="-3 3"/>
  </actuator>
</mujoco>
