<!-- PR2 for TransGrasp: generated from example-robot-data's pr2.urdf by `python -m transgrasp_env.pr2.derive`; see README.md here. Do not edit by hand. -->
<mujoco model="pr2">
  <compiler angle="radian" autolimits="true" fusestatic="true" />
  <default>
    <default class="pr2">
      <position dampratio="1" />
      <default class="visual">
        <geom type="mesh" contype="0" conaffinity="0" group="2" density="0" />
      </default>
      <default class="collision">
        <geom type="mesh" group="3" contype="2" conaffinity="0" density="0" rgba="0.5 0.3 0.3 0.4" />
      </default>
      <default class="frame">
        <site size="0.005" group="5" rgba="1 0.5 0 1" />
      </default>
      <default class="finger_pad">
        <geom type="box" group="3" contype="2" conaffinity="0" density="0" condim="4" priority="1" friction="1.5 0.02 0.002" solimp="0.95 0.99 0.001" rgba="0.3 0.3 0.8 0.5" />
      </default>
    </default>
  </default>
  <asset>
    <mesh name="base" file="meshes/base_v0/base.stl" />
    <mesh name="base_L" file="meshes/base_v0/base_L.stl" />
    <mesh name="caster" file="meshes/base_v0/caster.stl" />
    <mesh name="wheel" file="meshes/base_v0/wheel.stl" />
    <mesh name="torso_lift" file="meshes/torso_v0/torso_lift.stl" />
    <mesh name="torso_lift_L" file="meshes/torso_v0/torso_lift_L.stl" />
    <mesh name="head_pan" file="meshes/head_v0/head_pan.stl" />
    <mesh name="head_pan_L" file="meshes/head_v0/head_pan_L.stl" />
    <mesh name="head_tilt" file="meshes/head_v0/head_tilt.stl" />
    <mesh name="head_tilt_L" file="meshes/head_v0/head_tilt_L.stl" />
    <mesh name="tilting_hokuyo" file="meshes/tilting_laser_v0/tilting_hokuyo.stl" />
    <mesh name="tilting_hokuyo_L" file="meshes/tilting_laser_v0/tilting_hokuyo_L.stl" />
    <mesh name="shoulder_pan" file="meshes/shoulder_v0/shoulder_pan.stl" />
    <mesh name="shoulder_lift" file="meshes/shoulder_v0/shoulder_lift.stl" />
    <mesh name="upper_arm_roll" file="meshes/shoulder_v0/upper_arm_roll.stl" />
    <mesh name="upper_arm_roll_L" file="meshes/shoulder_v0/upper_arm_roll_L.stl" />
    <mesh name="upper_arm" file="meshes/upper_arm_v0/upper_arm.stl" />
    <mesh name="forearm_roll" file="meshes/upper_arm_v0/forearm_roll.stl" />
    <mesh name="forearm_roll_L" file="meshes/upper_arm_v0/forearm_roll_L.stl" />
    <mesh name="elbow_flex" file="meshes/upper_arm_v0/elbow_flex.stl" />
    <mesh name="forearm" file="meshes/forearm_v0/forearm.stl" />
    <mesh name="wrist_flex" file="meshes/forearm_v0/wrist_flex.stl" />
    <mesh name="wrist_roll" file="meshes/forearm_v0/wrist_roll.stl" />
    <mesh name="gripper_palm" file="meshes/gripper_v0/gripper_palm.stl" />
    <mesh name="l_finger" file="meshes/gripper_v0/l_finger.stl" />
    <mesh name="l_finger_tip" file="meshes/gripper_v0/l_finger_tip.stl" />
    <material name="pr2_white" rgba="0.87 0.87 0.85 1" specular="0.3" shininess="0.4" />
    <material name="pr2_light_grey" rgba="0.62 0.63 0.64 1" specular="0.3" shininess="0.4" />
    <material name="pr2_dark_grey" rgba="0.26 0.27 0.28 1" specular="0.3" shininess="0.4" />
    <material name="pr2_black" rgba="0.07 0.07 0.08 1" specular="0.3" shininess="0.4" />
  </asset>
  <worldbody>
    <body name="base_footprint" childclass="pr2" gravcomp="1">
      <inertial pos="0 0 0" mass="1" diaginertia="0.01 0.01 0.01" />
      <joint name="base_x_joint" type="slide" axis="1 0 0" damping="10" />
      <joint name="base_y_joint" type="slide" axis="0 1 0" damping="10" />
      <joint name="base_yaw_joint" type="hinge" axis="0 0 1" damping="10" />
      <body name="base_link" pos="0 0 0.051" gravcomp="1">
        <inertial pos="-0.061 0 0.293" quat="0.973598 0.00176356 -0.228065 -0.00944334" mass="116" diaginertia="6.29388 5.66925 3.04177" />
        <geom mesh="base" class="visual" material="pr2_dark_grey" />
        <geom mesh="base_L" class="collision" />
        <body name="base_laser_link" pos="0.275 0 0.252" gravcomp="1">
          <inertial pos="0 0 0" quat="0.707107 0.707107 0 0" mass="0.001" diaginertia="0.0001 0.0001 1e-06" />
          <site name="base_laser_link" class="frame" />
        </body>
        <body name="fl_caster_rotation_link" pos="0.2246 0.2246 0.0282" gravcomp="1">
          <inertial pos="0 0 0.07" quat="0.589921 -0.182261 -0.205712 0.759247" mass="3.47308" diaginertia="0.0153925 0.0125446 0.0114568" />
          <geom mesh="caster" class="visual" material="pr2_black" />
          <body name="fl_caster_l_wheel_link" pos="0 0.049 0" gravcomp="1">
            <inertial pos="0 0 0" quat="0.589921 -0.182261 -0.205712 0.759247" mass="0.44036" diaginertia="0.0153925 0.0125446 0.0114568" />
            <geom mesh="wheel" class="visual" material="pr2_black" />
            <site name="fl_caster_l_wheel_link" class="frame" />
          </body>
          <body name="fl_caster_r_wheel_link" pos="0 -0.049 0" gravcomp="1">
            <inertial pos="0 0 0" quat="0.589921 -0.182261 -0.205712 0.759247" mass="0.44036" diaginertia="0.0153925 0.0125446 0.0114568" />
            <geom mesh="wheel" class="visual" material="pr2_black" />
            <site name="fl_caster_r_wheel_link" class="frame" />
          </body>
          <site name="fl_caster_rotation_link" class="frame" />
        </body>
        <body name="fr_caster_rotation_link" pos="0.2246 -0.2246 0.0282" gravcomp="1">
          <inertial pos="0 0 0.07" quat="0.589921 -0.182261 -0.205712 0.759247" mass="3.47308" diaginertia="0.0153925 0.0125446 0.0114568" />
          <geom mesh="caster" class="visual" material="pr2_black" />
          <body name="fr_caster_l_wheel_link" pos="0 0.049 0" gravcomp="1">
            <inertial pos="0 0 0" quat="0.589921 -0.182261 -0.205712 0.759247" mass="0.44036" diaginertia="0.0153925 0.0125446 0.0114568" />
            <geom mesh="wheel" class="visual" material="pr2_black" />
            <site name="fr_caster_l_wheel_link" class="frame" />
          </body>
          <body name="fr_caster_r_wheel_link" pos="0 -0.049 0" gravcomp="1">
            <inertial pos="0 0 0" quat="0.589921 -0.182261 -0.205712 0.759247" mass="0.44036" diaginertia="0.0153925 0.0125446 0.0114568" />
            <geom mesh="wheel" class="visual" material="pr2_black" />
            <site name="fr_caster_r_wheel_link" class="frame" />
          </body>
          <site name="fr_caster_rotation_link" class="frame" />
        </body>
        <body name="bl_caster_rotation_link" pos="-0.2246 0.2246 0.0282" gravcomp="1">
          <inertial pos="0 0 0.07" quat="0.589921 -0.182261 -0.205712 0.759247" mass="3.47308" diaginertia="0.0153925 0.0125446 0.0114568" />
          <geom mesh="caster" class="visual" material="pr2_black" />
          <body name="bl_caster_l_wheel_link" pos="0 0.049 0" gravcomp="1">
            <inertial pos="0 0 0" quat="0.589921 -0.182261 -0.205712 0.759247" mass="0.44036" diaginertia="0.0153925 0.0125446 0.0114568" />
            <geom mesh="wheel" class="visual" material="pr2_black" />
            <site name="bl_caster_l_wheel_link" class="frame" />
          </body>
          <body name="bl_caster_r_wheel_link" pos="0 -0.049 0" gravcomp="1">
            <inertial pos="0 0 0" quat="0.589921 -0.182261 -0.205712 0.759247" mass="0.44036" diaginertia="0.0153925 0.0125446 0.0114568" />
            <geom mesh="wheel" class="visual" material="pr2_black" />
            <site name="bl_caster_r_wheel_link" class="frame" />
          </body>
          <site name="bl_caster_rotation_link" class="frame" />
        </body>
        <body name="br_caster_rotation_link" pos="-0.2246 -0.2246 0.0282" gravcomp="1">
          <inertial pos="0 0 0.07" quat="0.589921 -0.182261 -0.205712 0.759247" mass="3.47308" diaginertia="0.0153925 0.0125446 0.0114568" />
          <geom mesh="caster" class="visual" material="pr2_black" />
          <body name="br_caster_l_wheel_link" pos="0 0.049 0" gravcomp="1">
            <inertial pos="0 0 0" quat="0.589921 -0.182261 -0.205712 0.759247" mass="0.44036" diaginertia="0.0153925 0.0125446 0.0114568" />
            <geom mesh="wheel" class="visual" material="pr2_black" />
            <site name="br_caster_l_wheel_link" class="frame" />
          </body>
          <body name="br_caster_r_wheel_link" pos="0 -0.049 0" gravcomp="1">
            <inertial pos="0 0 0" quat="0.589921 -0.182261 -0.205712 0.759247" mass="0.44036" diaginertia="0.0153925 0.0125446 0.0114568" />
            <geom mesh="wheel" class="visual" material="pr2_black" />
            <site name="br_caster_r_wheel_link" class="frame" />
          </body>
          <site name="br_caster_rotation_link" class="frame" />
        </body>
        <body name="torso_lift_link" pos="-0.05 0 0.739675" gravcomp="1">
          <inertial pos="-0.1 0 -0.0885" quat="0.999335 0.00762631 0.0354529 0.00371175" mass="36.248" diaginertia="2.78307 2.51045 0.514581" />
          <joint name="torso_lift_joint" type="slide" range="0.0 0.31" actuatorfrcrange="-10000 10000" damping="20000" />
          <geom mesh="torso_lift" class="visual" material="pr2_light_grey" />
          <geom mesh="torso_lift_L" class="collision" />
          <body name="imu_link" pos="-0.02977 -0.1497 0.164" quat="0 0 1 0" gravcomp="1">
            <inertial pos="0 0 0" quat="0.707107 0.707107 0 0" mass="0.001" diaginertia="0.0001 0.0001 1e-06" />
            <site name="imu_link" class="frame" />
          </body>
          <body name="head_pan_link" pos="-0.01707 0 0.38145" gravcomp="1">
            <inertial pos="-0.005717 0.010312 -0.029649" quat="-0.14527 0.703536 0.0770465 0.691373" mass="1.61112" diaginertia="0.00865153 0.00523378 0.00477857" />
            <joint name="head_pan_joint" range="-3.007 3.007" actuatorfrcrange="-2.645 2.645" damping="1" armature="0.01" />
            <geom mesh="head_pan" class="visual" material="pr2_dark_grey" />
            <geom mesh="head_pan_L" class="collision" />
            <body name="head_tilt_link" pos="0.068 0 0" gravcomp="1">
              <inertial pos="0.041935 0.003569 0.028143" quat="0.538183 -0.126356 -0.109825 0.826034" mass="1.74973" diaginertia="0.0120282 0.0111449 0.00482039" />
              <joint name="head_tilt_joint" range="-0.471238 1.39626" actuatorfrcrange="-15 15" damping="1" axis="0 1 0" armature="0.01" />
              <geom mesh="head_tilt" class="visual" material="pr2_white" />
              <geom mesh="head_tilt_L" class="collision" />
              <body name="head_plate_frame" pos="0.0232 0 0.0645" gravcomp="1">
                <inertial pos="0 0 0" mass="0.01" diaginertia="0.001 0.001 0.001" />
                <body name="sensor_mount_link" gravcomp="1">
                  <inertial pos="0 0 0" quat="0.5 0.5 -0.5 0.5" mass="0.05" diaginertia="0.004 0.004 0.004" />
                  <body name="high_def_frame" pos="0 -0.109 0.035" gravcomp="1">
                    <inertial pos="0 0 0" mass="0.01" diaginertia="0.001 0.001 0.001" />
                    <geom size="0.02 0.02 0.02" pos="-0.02 0 0" type="box" class="visual" material="pr2_black" />
                    <body name="high_def_optical_frame" quat="0.5 -0.5 0.5 -0.5" gravcomp="1">
                      <inertial pos="0 0 0" mass="0.01" diaginertia="0.001 0.001 0.001" />
                      <geom size="0.02 0.025" quat="0.707107 0 0 0.707107" type="cylinder" class="visual" material="pr2_black" />
                      <site name="high_def_optical_frame" class="frame" />
                    </body>
                    <site name="high_def_frame" class="frame" />
                  </body>
                  <body name="double_stereo_link" pos="0 0 0.003" gravcomp="1">
                    <inertial pos="0 0 0" quat="0.5 0.5 -0.5 0.5" mass="0.1" diaginertia="0.004 0.004 0.004" />
                    <geom size="0.01 0.06 0.025" pos="-0.01 0 0.025" type="box" class="visual" material="pr2_black" />
                    <geom size="0.01 0.06 0.025" pos="-0.01 0 0.025" type="box" class="collision" />
                    <body name="wide_stereo_link" pos="0 0.03 0.0305" gravcomp="1">
                      <inertial pos="0 0 0" mass="0.1" diaginertia="0.01 0.01 0.01" />
                      <body name="wide_stereo_optical_frame" quat="0.5 -0.5 0.5 -0.5" gravcomp="1">
                        <site name="wide_stereo_optical_frame" class="frame" />
                      </body>
                      <body name="wide_stereo_gazebo_l_stereo_camera_frame" gravcomp="1">
                        <inertial pos="0 0 0" mass="0.01" diaginertia="0.001 0.001 0.001" />
                        <body name="wide_stereo_gazebo_l_stereo_camera_optical_frame" quat="0.5 -0.5 0.5 -0.5" gravcomp="1">
                          <site name="wide_stereo_gazebo_l_stereo_camera_optical_frame" class="frame" />
                        </body>
                        <body name="wide_stereo_gazebo_r_stereo_camera_frame" pos="0 -0.09 0" gravcomp="1">
                          <inertial pos="0 0 0" mass="0.01" diaginertia="0.001 0.001 0.001" />
                          <body name="wide_stereo_gazebo_r_stereo_camera_optical_frame" quat="0.5 -0.5 0.5 -0.5" gravcomp="1">
                            <site name="wide_stereo_gazebo_r_stereo_camera_optical_frame" class="frame" />
                          </body>
                          <site name="wide_stereo_gazebo_r_stereo_camera_frame" class="frame" />
                        </body>
                        <site name="wide_stereo_gazebo_l_stereo_camera_frame" class="frame" />
                      </body>
                      <site name="wide_stereo_link" class="frame" />
                    </body>
                    <body name="narrow_stereo_link" pos="0 0.06 0.0305" gravcomp="1">
                      <inertial pos="0 0 0" mass="0.1" diaginertia="0.01 0.01 0.01" />
                      <body name="narrow_stereo_optical_frame" quat="0.5 -0.5 0.5 -0.5" gravcomp="1">
                        <site name="narrow_stereo_optical_frame" class="frame" />
                      </body>
                      <body name="narrow_stereo_gazebo_l_stereo_camera_frame" gravcomp="1">
                        <inertial pos="0 0 0" mass="0.01" diaginertia="0.001 0.001 0.001" />
                        <body name="narrow_stereo_gazebo_l_stereo_camera_optical_frame" quat="0.5 -0.5 0.5 -0.5" gravcomp="1">
                          <site name="narrow_stereo_gazebo_l_stereo_camera_optical_frame" class="frame" />
                        </body>
                        <body name="narrow_stereo_gazebo_r_stereo_camera_frame" pos="0 -0.09 0" gravcomp="1">
                          <inertial pos="0 0 0" mass="0.01" diaginertia="0.001 0.001 0.001" />
                          <body name="narrow_stereo_gazebo_r_stereo_camera_optical_frame" quat="0.5 -0.5 0.5 -0.5" gravcomp="1">
                            <site name="narrow_stereo_gazebo_r_stereo_camera_optical_frame" class="frame" />
                          </body>
                          <site name="narrow_stereo_gazebo_r_stereo_camera_frame" class="frame" />
                        </body>
                        <site name="narrow_stereo_gazebo_l_stereo_camera_frame" class="frame" />
                      </body>
                      <site name="narrow_stereo_link" class="frame" />
                    </body>
                    <site name="double_stereo_link" class="frame" />
                  </body>
                  <site name="sensor_mount_link" class="frame" />
                </body>
                <site name="head_plate_frame" class="frame" />
                <body name="head_mount_kinect_link" pos="-0.01 0 0.125" gravcomp="1">
                  <inertial pos="-0.02 0 0" mass="0.5" diaginertia="0.003 0.0005 0.003" />
                  <geom class="collision" type="box" size="0.022 0.14 0.02" pos="-0.024 0 0" material="pr2_black" />
                  <geom class="collision" type="box" size="0.02 0.03 0.015" pos="-0.03 0 -0.035" material="pr2_black" />
                  <camera name="head_kinect" pos="0.001 0 0" xyaxes="0 -1 0 0 0 1" resolution="640 480" focalpixel="589.367 609.275" principalpixel="0 0" sensorsize="0.0064 0.0048" />
                  <site name="head_mount_kinect_optical_frame" class="frame" pos="0.001 0 0" quat="0.5 -0.5 0.5 -0.5" />
                  <site name="head_mount_kinect_link" class="frame" />
                </body>
              </body>
            </body>
          </body>
          <body name="laser_tilt_mount_link" pos="0.09893 0 0.227" gravcomp="1">
            <inertial pos="-0.03 0 -0.03" quat="0.707107 0.707107 0 0" mass="0.05" diaginertia="0.0001 0.0001 1e-05" />
            <joint name="laser_tilt_mount_joint" range="-0.7854 1.48353" actuatorfrcrange="-0.65 0.65" damping="0.008" axis="0 1 0" armature="0.001" />
            <geom mesh="tilting_hokuyo" class="visual" material="pr2_black" />
            <geom mesh="tilting_hokuyo_L" class="collision" />
            <body name="laser_tilt_link" pos="0 0 0.03" gravcomp="1">
              <inertial pos="0 0 0" quat="0.707107 0.707107 0 0" mass="0.001" diaginertia="0.0001 0.0001 1e-06" />
              <site name="laser_tilt_link" class="frame" />
            </body>
          </body>
          <body name="r_shoulder_pan_link" pos="0 -0.188 0" gravcomp="1">
            <inertial pos="-0.001201 0.024513 -0.098231" quat="0.927482 -0.0876561 0.0740594 -0.355821" mass="25.7993" diaginertia="0.934201 0.837701 0.242033" />
            <joint name="r_shoulder_pan_joint" range="-2.2853981634 0.714601836603" actuatorfrcrange="-30 30" damping="10" armature="0.2" />
            <geom mesh="shoulder_pan" class="visual" material="pr2_white" />
            <geom mesh="shoulder_pan" class="collision" />
            <body name="r_shoulder_lift_link" pos="0.1 0 0" gravcomp="1">
              <inertial pos="0.02195 -0.02664 -0.03127" quat="0.791779 0.478014 0.238984 0.295762" mass="2.74988" diaginertia="0.0261874 0.0207302 0.0151681" />
              <joint name="r_shoulder_lift_joint" range="-0.5236 1.3963" actuatorfrcrange="-30 30" damping="10" axis="0 1 0" armature="0.2" />
              <geom mesh="shoulder_lift" class="visual" material="pr2_light_grey" />
              <geom mesh="shoulder_lift" class="collision" />
              <body name="r_upper_arm_roll_link" gravcomp="1">
                <inertial pos="0 0 0" mass="0.1" diaginertia="0.01 0.01 0.01" />
                <joint name="r_upper_arm_roll_joint" range="-3.9 0.8" actuatorfrcrange="-30 30" damping="0.1" axis="1 0 0" armature="0.1" />
                <geom mesh="upper_arm_roll" class="visual" material="pr2_dark_grey" />
                <geom mesh="upper_arm_roll_L" class="collision" />
                <body name="r_upper_arm_link" gravcomp="1">
                  <inertial pos="0.21398 -0.01621 -0.0002" quat="-0.0450196 0.697462 -0.088537 0.709705" mass="6.01769" diaginertia="0.0761385 0.0749307 0.0151327" />
                  <geom mesh="upper_arm" class="visual" material="pr2_white" />
                  <geom mesh="upper_arm" class="collision" />
                  <body name="r_elbow_flex_link" pos="0.4 0 0" gravcomp="1">
                    <inertial pos="0.01014 0.00032 -0.01211" quat="0.308784 0.646797 0.639077 0.279084" mass="1.90327" diaginertia="0.00441852 0.00396477 0.00308977" />
                    <joint name="r_elbow_flex_joint" range="-2.3213 0.00" actuatorfrcrange="-30 30" damping="1" axis="0 1 0" armature="0.1" />
                    <geom mesh="elbow_flex" class="visual" material="pr2_light_grey" />
                    <geom mesh="elbow_flex" class="collision" />
                    <body name="r_forearm_roll_link" gravcomp="1">
                      <inertial pos="0 0 0" mass="0.1" diaginertia="0.01 0.01 0.01" />
                      <joint name="r_forearm_roll_joint" actuatorfrcrange="-30 30" damping="0.1" axis="1 0 0" limited="false" armature="0.05" />
                      <geom mesh="forearm_roll" class="visual" material="pr2_dark_grey" />
                      <geom mesh="forearm_roll_L" class="collision" />
                      <body name="r_forearm_link" gravcomp="1">
                        <inertial pos="0.18791 -0.00017 -0.00912" quat="-0.000586585 0.726286 -0.0039687 0.687381" mass="2.57968" diaginertia="0.0166326 0.0150775 0.00360892" />
                        <geom mesh="forearm" class="visual" material="pr2_white" />
                        <geom mesh="forearm" class="collision" />
                        <body name="r_wrist_flex_link" pos="0.321 0 0" gravcomp="1">
                          <inertial pos="-0.00157 0 -0.00075" quat="0.695976 0.696411 -0.12356 0.123942" mass="0.61402" diaginertia="0.000652771 0.000643391 0.000198244" />
                          <joint name="r_wrist_flex_joint" range="-2.094 0.0" actuatorfrcrange="-10 10" damping="0.1" axis="0 1 0" armature="0.02" />
                          <geom mesh="wrist_flex" class="visual" material="pr2_light_grey" />
                          <geom mesh="wrist_flex" class="collision" />
                          <body name="r_wrist_roll_link" gravcomp="1">
                            <inertial pos="0 0 0" mass="0.1" diaginertia="0.01 0.01 0.01" />
                            <joint name="r_wrist_roll_joint" actuatorfrcrange="-10 10" damping="0.1" axis="1 0 0" limited="false" armature="0.02" />
                            <geom mesh="wrist_roll" class="visual" material="pr2_dark_grey" />
                            <body name="r_gripper_palm_link" gravcomp="1">
                              <inertial pos="0.06623 0.00053 -0.00119" quat="-0.0181842 0.706274 0.0160771 0.707523" mass="0.58007" diaginertia="0.000865637 0.000678178 0.000351471" />
                              <geom mesh="gripper_palm" class="visual" material="pr2_dark_grey" />
                              <geom mesh="gripper_palm" class="collision" />
                              <body name="r_gripper_led_frame" pos="0.0513 0 0.0244" gravcomp="1">
                                <site name="r_gripper_led_frame" class="frame" />
                              </body>
                              <body name="r_gripper_motor_accelerometer_link" gravcomp="1">
                                <inertial pos="0 0 0" mass="0.001" diaginertia="0.001 0.001 0.001" />
                                <site name="r_gripper_motor_accelerometer_link" class="frame" />
                              </body>
                              <body name="r_gripper_tool_frame" pos="0.18 0 0" gravcomp="1">
                                <site name="r_gripper_tool_frame" class="frame" />
                              </body>
                              <body name="r_gripper_l_finger_link" pos="0.07691 0.01 0" gravcomp="1">
                                <inertial pos="0.03598 0.0173 -0.00164" quat="0.57444 0.429111 0.518782 0.465562" mass="0.17126" diaginertia="0.00019774 0.000181336 7.66239e-05" />
                                <joint name="r_gripper_l_finger_joint" range="0.0 0.548" actuatorfrcrange="-1000 1000" damping="0.2" armature="0.002" />
                                <geom mesh="l_finger" class="visual" material="pr2_light_grey" />
                                <geom mesh="l_finger" class="collision" />
                                <body name="r_gripper_l_finger_tip_link" pos="0.09137 0.00495 0" gravcomp="1">
                                  <inertial pos="0.00423 0.00284 0" quat="0.249588 0.661594 -0.249588 0.661594" mass="0.04419" diaginertia="1.54177e-05 1.50049e-05 3.23624e-06" />
                                  <joint name="r_gripper_l_finger_tip_joint" range="0.0 0.548" actuatorfrcrange="-1000 1000" damping="0.01" axis="0 0 -1" armature="0.002" />
                                  <geom mesh="l_finger_tip" class="visual" material="pr2_black" />
                                  <geom name="r_gripper_l_finger_tip_pad" class="finger_pad" size="0.016 0.003 0.0095" pos="0.0135 -0.0128 0" />
                                </body>
                              </body>
                              <body name="r_gripper_r_finger_link" pos="0.07691 -0.01 0" gravcomp="1">
                                <inertial pos="0.03576 -0.01736 -0.00095" quat="0.474684 0.510909 0.446353 0.560727" mass="0.17389" diaginertia="0.000198903 0.00018134 7.66847e-05" />
                                <joint name="r_gripper_r_finger_joint" range="0.0 0.548" actuatorfrcrange="-1000 1000" damping="0.2" axis="0 0 -1" armature="0.002" />
                                <geom quat="0 1 0 0" mesh="l_finger" class="visual" material="pr2_light_grey" />
                                <geom quat="0 1 0 0" mesh="l_finger" class="collision" />
                                <body name="r_gripper_r_finger_tip_link" pos="0.09137 -0.00495 0" gravcomp="1">
                                  <inertial pos="0.00423 -0.00284 0" quat="-0.249588 0.661594 0.249588 0.661594" mass="0.04419" diaginertia="1.54177e-05 1.50049e-05 3.23624e-06" />
                                  <joint name="r_gripper_r_finger_tip_joint" range="0.0 0.548" actuatorfrcrange="-1000 1000" damping="0.01" armature="0.002" />
                                  <geom quat="0 1 0 0" mesh="l_finger_tip" class="visual" material="pr2_black" />
                                  <body name="r_gripper_l_finger_tip_frame" gravcomp="1">
                                    <site name="r_gripper_l_finger_tip_frame" class="frame" />
                                  </body>
                                  <geom name="r_gripper_r_finger_tip_pad" class="finger_pad" size="0.016 0.003 0.0095" pos="0.0135 0.0128 0" />
                                </body>
                              </body>
                              <body name="r_gripper_l_parallel_link" pos="0.05891 0.031 0" gravcomp="1">
                                <inertial pos="0.03598 0.0173 -0.00164" quat="0.57444 0.429111 0.518782 0.465562" mass="0.17126" diaginertia="0.00019774 0.000181336 7.66239e-05" />
                                <site name="r_gripper_l_parallel_link" class="frame" />
                              </body>
                              <body name="r_gripper_r_parallel_link" pos="0.05891 -0.031 0" gravcomp="1">
                                <inertial pos="0.03576 -0.01736 -0.00095" quat="0.474684 0.510909 0.446353 0.560727" mass="0.17389" diaginertia="0.000198903 0.00018134 7.66847e-05" />
                                <site name="r_gripper_r_parallel_link" class="frame" />
                              </body>
                              <site name="r_gripper_palm_link" class="frame" />
                            </body>
                          </body>
                        </body>
                        <site name="r_forearm_link" class="frame" />
                      </body>
                      <body name="r_forearm_cam_frame" pos="0.135 0 0.044" quat="0.679288 0.679288 -0.196387 0.196387" gravcomp="1">
                        <inertial pos="0 0 0" mass="0.01" diaginertia="0.001 0.001 0.001" />
                        <body name="r_forearm_cam_optical_frame" quat="0.5 -0.5 0.5 -0.5" gravcomp="1">
                          <site name="r_forearm_cam_optical_frame" class="frame" />
                        </body>
                        <site name="r_forearm_cam_frame" class="frame" />
                      </body>
                    </body>
                  </body>
                  <site name="r_upper_arm_link" class="frame" />
                </body>
              </body>
            </body>
          </body>
          <body name="l_shoulder_pan_link" pos="0 0.188 0" gravcomp="1">
            <inertial pos="-0.001201 0.024513 -0.098231" quat="0.927482 -0.0876561 0.0740594 -0.355821" mass="25.7993" diaginertia="0.934201 0.837701 0.242033" />
            <joint name="l_shoulder_pan_joint" range="-0.714601836603 2.2853981634" actuatorfrcrange="-30 30" damping="10" armature="0.2" />
            <geom mesh="shoulder_pan" class="visual" material="pr2_white" />
            <geom mesh="shoulder_pan" class="collision" />
            <body name="l_shoulder_lift_link" pos="0.1 0 0" gravcomp="1">
              <inertial pos="0.02195 -0.02664 -0.03127" quat="0.791779 0.478014 0.238984 0.295762" mass="2.74988" diaginertia="0.0261874 0.0207302 0.0151681" />
              <joint name="l_shoulder_lift_joint" range="-0.5236 1.3963" actuatorfrcrange="-30 30" damping="10" axis="0 1 0" armature="0.2" />
              <geom mesh="shoulder_lift" class="visual" material="pr2_light_grey" />
              <geom mesh="shoulder_lift" class="collision" />
              <body name="l_upper_arm_roll_link" gravcomp="1">
                <inertial pos="0 0 0" mass="0.1" diaginertia="0.01 0.01 0.01" />
                <joint name="l_upper_arm_roll_joint" range="-0.8 3.9" actuatorfrcrange="-30 30" damping="0.1" axis="1 0 0" armature="0.1" />
                <geom mesh="upper_arm_roll" class="visual" material="pr2_dark_grey" />
                <geom mesh="upper_arm_roll_L" class="collision" />
                <body name="l_upper_arm_link" gravcomp="1">
                  <inertial pos="0.21405 0.01658 -0.00057" quat="-0.0909011 0.708675 -0.0516381 0.697746" mass="6.01769" diaginertia="0.0760697 0.0748821 0.0151071" />
                  <geom mesh="upper_arm" class="visual" material="pr2_white" />
                  <geom mesh="upper_arm" class="collision" />
                  <body name="l_elbow_flex_link" pos="0.4 0 0" gravcomp="1">
                    <inertial pos="0.01014 0.00032 -0.01211" quat="0.308784 0.646797 0.639077 0.279084" mass="1.90327" diaginertia="0.00441852 0.00396477 0.00308977" />
                    <joint name="l_elbow_flex_joint" range="-2.3213 0.00" actuatorfrcrange="-30 30" damping="1" axis="0 1 0" armature="0.1" />
                    <geom mesh="elbow_flex" class="visual" material="pr2_light_grey" />
                    <geom mesh="elbow_flex" class="collision" />
                    <body name="l_forearm_roll_link" gravcomp="1">
                      <inertial pos="0 0 0" mass="0.1" diaginertia="0.01 0.01 0.01" />
                      <joint name="l_forearm_roll_joint" actuatorfrcrange="-30 30" damping="0.1" axis="1 0 0" limited="false" armature="0.05" />
                      <geom mesh="forearm_roll" class="visual" material="pr2_dark_grey" />
                      <geom mesh="forearm_roll_L" class="collision" />
                      <body name="l_forearm_link" gravcomp="1">
                        <inertial pos="0.18791 -0.00017 -0.00912" quat="-0.000586585 0.726286 -0.0039687 0.687381" mass="2.57968" diaginertia="0.0166326 0.0150775 0.00360892" />
                        <geom mesh="forearm" class="visual" material="pr2_white" />
                        <geom mesh="forearm" class="collision" />
                        <body name="l_wrist_flex_link" pos="0.321 0 0" gravcomp="1">
                          <inertial pos="-0.00157 0 -0.00075" quat="0.695976 0.696411 -0.12356 0.123942" mass="0.61402" diaginertia="0.000652771 0.000643391 0.000198244" />
                          <joint name="l_wrist_flex_joint" range="-2.094 0.0" actuatorfrcrange="-10 10" damping="0.1" axis="0 1 0" armature="0.02" />
                          <geom mesh="wrist_flex" class="visual" material="pr2_light_grey" />
                          <geom mesh="wrist_flex" class="collision" />
                          <body name="l_wrist_roll_link" gravcomp="1">
                            <inertial pos="0 0 0" mass="0.1" diaginertia="0.01 0.01 0.01" />
                            <joint name="l_wrist_roll_joint" actuatorfrcrange="-10 10" damping="0.1" axis="1 0 0" limited="false" armature="0.02" />
                            <geom mesh="wrist_roll" class="visual" material="pr2_dark_grey" />
                            <body name="l_gripper_palm_link" gravcomp="1">
                              <inertial pos="0.06623 0.00053 -0.00119" quat="-0.0181842 0.706274 0.0160771 0.707523" mass="0.58007" diaginertia="0.000865637 0.000678178 0.000351471" />
                              <geom mesh="gripper_palm" class="visual" material="pr2_dark_grey" />
                              <geom mesh="gripper_palm" class="collision" />
                              <body name="l_gripper_led_frame" pos="0.0513 0 0.0244" gravcomp="1">
                                <site name="l_gripper_led_frame" class="frame" />
                              </body>
                              <body name="l_gripper_motor_accelerometer_link" gravcomp="1">
                                <inertial pos="0 0 0" mass="0.001" diaginertia="0.001 0.001 0.001" />
                                <site name="l_gripper_motor_accelerometer_link" class="frame" />
                              </body>
                              <body name="l_gripper_tool_frame" pos="0.18 0 0" gravcomp="1">
                                <site name="l_gripper_tool_frame" class="frame" />
                              </body>
                              <body name="l_gripper_l_finger_link" pos="0.07691 0.01 0" gravcomp="1">
                                <inertial pos="0.03598 0.0173 -0.00164" quat="0.57444 0.429111 0.518782 0.465562" mass="0.17126" diaginertia="0.00019774 0.000181336 7.66239e-05" />
                                <joint name="l_gripper_l_finger_joint" range="0.0 0.548" actuatorfrcrange="-1000 1000" damping="0.2" armature="0.002" />
                                <geom mesh="l_finger" class="visual" material="pr2_light_grey" />
                                <geom mesh="l_finger" class="collision" />
                                <body name="l_gripper_l_finger_tip_link" pos="0.09137 0.00495 0" gravcomp="1">
                                  <inertial pos="0.00423 0.00284 0" quat="0.249588 0.661594 -0.249588 0.661594" mass="0.04419" diaginertia="1.54177e-05 1.50049e-05 3.23624e-06" />
                                  <joint name="l_gripper_l_finger_tip_joint" range="0.0 0.548" actuatorfrcrange="-1000 1000" damping="0.01" axis="0 0 -1" armature="0.002" />
                                  <geom mesh="l_finger_tip" class="visual" material="pr2_black" />
                                  <geom name="l_gripper_l_finger_tip_pad" class="finger_pad" size="0.016 0.003 0.0095" pos="0.0135 -0.0128 0" />
                                </body>
                              </body>
                              <body name="l_gripper_r_finger_link" pos="0.07691 -0.01 0" gravcomp="1">
                                <inertial pos="0.03576 -0.01736 -0.00095" quat="0.474684 0.510909 0.446353 0.560727" mass="0.17389" diaginertia="0.000198903 0.00018134 7.66847e-05" />
                                <joint name="l_gripper_r_finger_joint" range="0.0 0.548" actuatorfrcrange="-1000 1000" damping="0.2" axis="0 0 -1" armature="0.002" />
                                <geom quat="0 1 0 0" mesh="l_finger" class="visual" material="pr2_light_grey" />
                                <geom quat="0 1 0 0" mesh="l_finger" class="collision" />
                                <body name="l_gripper_r_finger_tip_link" pos="0.09137 -0.00495 0" gravcomp="1">
                                  <inertial pos="0.00423 -0.00284 0" quat="-0.249588 0.661594 0.249588 0.661594" mass="0.04419" diaginertia="1.54177e-05 1.50049e-05 3.23624e-06" />
                                  <joint name="l_gripper_r_finger_tip_joint" range="0.0 0.548" actuatorfrcrange="-1000 1000" damping="0.01" armature="0.002" />
                                  <geom quat="0 1 0 0" mesh="l_finger_tip" class="visual" material="pr2_black" />
                                  <body name="l_gripper_l_finger_tip_frame" gravcomp="1">
                                    <site name="l_gripper_l_finger_tip_frame" class="frame" />
                                  </body>
                                  <geom name="l_gripper_r_finger_tip_pad" class="finger_pad" size="0.016 0.003 0.0095" pos="0.0135 0.0128 0" />
                                </body>
                              </body>
                              <body name="l_gripper_l_parallel_link" pos="0.05891 0.031 0" gravcomp="1">
                                <inertial pos="0.03598 0.0173 -0.00164" quat="0.57444 0.429111 0.518782 0.465562" mass="0.17126" diaginertia="0.00019774 0.000181336 7.66239e-05" />
                                <site name="l_gripper_l_parallel_link" class="frame" />
                              </body>
                              <body name="l_gripper_r_parallel_link" pos="0.05891 -0.031 0" gravcomp="1">
                                <inertial pos="0.03576 -0.01736 -0.00095" quat="0.474684 0.510909 0.446353 0.560727" mass="0.17389" diaginertia="0.000198903 0.00018134 7.66847e-05" />
                                <site name="l_gripper_r_parallel_link" class="frame" />
                              </body>
                              <site name="l_gripper_palm_link" class="frame" />
                            </body>
                          </body>
                        </body>
                        <site name="l_forearm_link" class="frame" />
                      </body>
                      <body name="l_forearm_cam_frame" pos="0.135 0 0.044" quat="0.679288 -0.679288 -0.196387 -0.196387" gravcomp="1">
                        <inertial pos="0 0 0" mass="0.01" diaginertia="0.001 0.001 0.001" />
                        <body name="l_forearm_cam_optical_frame" quat="0.5 -0.5 0.5 -0.5" gravcomp="1">
                          <site name="l_forearm_cam_optical_frame" class="frame" />
                        </body>
                        <site name="l_forearm_cam_frame" class="frame" />
                      </body>
                    </body>
                  </body>
                  <site name="l_upper_arm_link" class="frame" />
                </body>
              </body>
            </body>
          </body>
        </body>
        <site name="base_link" class="frame" />
      </body>
    </body>
  </worldbody>
  <equality>
    <joint joint1="r_gripper_r_finger_joint" joint2="r_gripper_l_finger_joint" />
    <joint joint1="r_gripper_l_finger_tip_joint" joint2="r_gripper_l_finger_joint" />
    <joint joint1="r_gripper_r_finger_tip_joint" joint2="r_gripper_l_finger_joint" />
    <joint joint1="l_gripper_r_finger_joint" joint2="l_gripper_l_finger_joint" />
    <joint joint1="l_gripper_l_finger_tip_joint" joint2="l_gripper_l_finger_joint" />
    <joint joint1="l_gripper_r_finger_tip_joint" joint2="l_gripper_l_finger_joint" />
  </equality>
  <actuator>
    <position name="base_x" joint="base_x_joint" class="pr2" kp="40000" ctrlrange="-10 10" />
    <position name="base_y" joint="base_y_joint" class="pr2" kp="40000" ctrlrange="-10 10" />
    <position name="base_yaw" joint="base_yaw_joint" class="pr2" kp="8000" ctrlrange="-10 10" />
    <position name="torso_lift" joint="torso_lift_joint" class="pr2" kp="40000" inheritrange="1" />
    <position name="head_pan" joint="head_pan_joint" class="pr2" kp="40" inheritrange="1" />
    <position name="head_tilt" joint="head_tilt_joint" class="pr2" kp="60" inheritrange="1" />
    <position name="laser_tilt_mount" joint="laser_tilt_mount_joint" class="pr2" kp="5" inheritrange="1" />
    <position name="r_shoulder_pan" joint="r_shoulder_pan_joint" class="pr2" kp="1200" inheritrange="1" />
    <position name="r_shoulder_lift" joint="r_shoulder_lift_joint" class="pr2" kp="1200" inheritrange="1" />
    <position name="r_upper_arm_roll" joint="r_upper_arm_roll_joint" class="pr2" kp="600" inheritrange="1" />
    <position name="r_elbow_flex" joint="r_elbow_flex_joint" class="pr2" kp="600" inheritrange="1" />
    <position name="r_forearm_roll" joint="r_forearm_roll_joint" class="pr2" kp="150" ctrlrange="-6.283185 6.283185" />
    <position name="r_wrist_flex" joint="r_wrist_flex_joint" class="pr2" kp="110" inheritrange="1" />
    <position name="r_wrist_roll" joint="r_wrist_roll_joint" class="pr2" kp="60" ctrlrange="-6.283185 6.283185" />
    <position name="l_shoulder_pan" joint="l_shoulder_pan_joint" class="pr2" kp="1200" inheritrange="1" />
    <position name="l_shoulder_lift" joint="l_shoulder_lift_joint" class="pr2" kp="1200" inheritrange="1" />
    <position name="l_upper_arm_roll" joint="l_upper_arm_roll_joint" class="pr2" kp="600" inheritrange="1" />
    <position name="l_elbow_flex" joint="l_elbow_flex_joint" class="pr2" kp="600" inheritrange="1" />
    <position name="l_forearm_roll" joint="l_forearm_roll_joint" class="pr2" kp="150" ctrlrange="-6.283185 6.283185" />
    <position name="l_wrist_flex" joint="l_wrist_flex_joint" class="pr2" kp="110" inheritrange="1" />
    <position name="l_wrist_roll" joint="l_wrist_roll_joint" class="pr2" kp="60" ctrlrange="-6.283185 6.283185" />
    <position name="r_gripper" joint="r_gripper_l_finger_joint" class="pr2" kp="40" ctrlrange="0 0.548" forcerange="-6 6" />
    <position name="l_gripper" joint="l_gripper_l_finger_joint" class="pr2" kp="40" ctrlrange="0 0.548" forcerange="-6 6" />
  </actuator>
  <custom>
    <numeric name="torso_lift_joint_max_velocity" data="0.013" />
    <numeric name="head_pan_joint_max_velocity" data="6" />
    <numeric name="head_tilt_joint_max_velocity" data="5" />
    <numeric name="laser_tilt_mount_joint_max_velocity" data="10" />
    <numeric name="r_shoulder_pan_joint_max_velocity" data="2.088" />
    <numeric name="r_shoulder_lift_joint_max_velocity" data="2.082" />
    <numeric name="r_upper_arm_roll_joint_max_velocity" data="3.27" />
    <numeric name="r_elbow_flex_joint_max_velocity" data="3.3" />
    <numeric name="r_forearm_roll_joint_max_velocity" data="3.6" />
    <numeric name="r_wrist_flex_joint_max_velocity" data="3.078" />
    <numeric name="r_wrist_roll_joint_max_velocity" data="3.6" />
    <numeric name="r_gripper_l_finger_joint_max_velocity" data="0.5" />
    <numeric name="r_gripper_l_finger_tip_joint_max_velocity" data="0.5" />
    <numeric name="r_gripper_r_finger_joint_max_velocity" data="0.5" />
    <numeric name="r_gripper_r_finger_tip_joint_max_velocity" data="0.5" />
    <numeric name="l_shoulder_pan_joint_max_velocity" data="2.088" />
    <numeric name="l_shoulder_lift_joint_max_velocity" data="2.082" />
    <numeric name="l_upper_arm_roll_joint_max_velocity" data="3.27" />
    <numeric name="l_elbow_flex_joint_max_velocity" data="3.3" />
    <numeric name="l_forearm_roll_joint_max_velocity" data="3.6" />
    <numeric name="l_wrist_flex_joint_max_velocity" data="3.078" />
    <numeric name="l_wrist_roll_joint_max_velocity" data="3.6" />
    <numeric name="l_gripper_l_finger_joint_max_velocity" data="0.5" />
    <numeric name="l_gripper_l_finger_tip_joint_max_velocity" data="0.5" />
    <numeric name="l_gripper_r_finger_joint_max_velocity" data="0.5" />
    <numeric name="l_gripper_r_finger_tip_joint_max_velocity" data="0.5" />
  </custom>
  <keyframe>
    <key name="home" qpos="0 0 0 0.2 0 0.75 0 -1.5 -0.3 -1.5 -1.9 3.14159 -1.2 3.14159 0.3 0.3 0.3 0.3 1.5 -0.3 1.5 -1.9 3.14159 -1.2 3.14159 0.3 0.3 0.3 0.3" ctrl="0 0 0 0.2 0 0.75 0 -1.5 -0.3 -1.5 -1.9 3.14159 -1.2 3.14159 1.5 -0.3 1.5 -1.9 3.14159 -1.2 3.14159 0.3 0.3" />
  </keyframe>
</mujoco>
