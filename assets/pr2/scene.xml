<!-- The PR2 on a floor: the base of every TransGrasp scene (transgrasp_env.build_scene adds
     the table and the objects). Meshes come from the installed example-robot-data; load
     through transgrasp_env.load_pr2(), which sets the mesh directory. -->
<mujoco model="pr2 scene">
  <include file="pr2.xml"/>

  <!-- Resting objects sleep until something touches them: a table of glassware then costs
       about as much to step as the robot alone. -->
  <option timestep="0.01" integrator="implicitfast" cone="elliptic" impratio="10">
    <flag sleep="enable"/>
  </option>

  <statistic center="0.6 0 0.8" extent="1.6"/>

  <visual>
    <headlight diffuse="0.45 0.45 0.45" ambient="0.25 0.25 0.25" specular="0 0 0"/>
    <global azimuth="150" elevation="-20" offwidth="1280" offheight="960"/>
    <quality shadowsize="0"/>
  </visual>

  <asset>
    <texture type="skybox" builtin="gradient" rgb1="0.75 0.78 0.8" rgb2="0.35 0.37 0.4" width="64" height="64"/>
    <texture name="floor" type="2d" builtin="checker" rgb1="0.55 0.55 0.53" rgb2="0.5 0.5 0.48"
             width="256" height="256"/>
    <material name="floor" texture="floor" texrepeat="8 8" texuniform="true" reflectance="0"/>
  </asset>

  <worldbody>
    <light name="ceiling" pos="0.8 0 3" dir="0 0 -1" directional="true" castshadow="false"
           diffuse="0.6 0.6 0.6" specular="0.3 0.3 0.3"/>
    <camera name="overview" pos="2.1 -1.5 1.75" xyaxes="0.7071 0.7071 0 -0.2762 0.2762 0.9206" fovy="45"/>
    <!-- from the robot's front left: the right gripper reaching in, and the glass it grasps -->
    <camera name="grasp_view" pos="1.35 0.7 1.2" xyaxes="-0.7744 0.6327 0 -0.2087 -0.2554 0.9440" fovy="40"/>
    <!-- 200 m square, out past the far clipping plane (collision treats every plane as
         infinite): an infinite plane is drawn as tiles round the camera, which costs a
         software renderer several ms a frame -->
    <geom name="floor" type="plane" size="100 100 10" material="floor" contype="1" conaffinity="1"/>
  </worldbody>
</mujoco>
