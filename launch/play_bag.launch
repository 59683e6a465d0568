<!-- Play a bag through the pipeline on simulated time, with rviz unless rviz:=false. -->
<launch>
  <arg name="bag" doc="path of the bag to play"/>
  <arg name="rate" default="1.0" doc="playback speed factor"/>
  <arg name="start" default="0.0" doc="seconds into the bag to start at"/>
  <arg name="loop" default="false" doc="play the bag again and again (the tracker resets on the jump back)"/>
  <arg name="rviz" default="true"/>
  <arg name="input_topic" default="/points"/>
  <arg name="fixed_frame" default="odom"/>
  <arg name="base_frame" default="base_link"/>
  <arg name="enable_roi" default="false"/>
  <arg name="sensor_height" default="1.73"/>
  <arg name="motion_model" default="imm"/>
  <arg name="required" default="false" doc="true: shut everything down when the bag ends"/>

  <param name="use_sim_time" value="true"/>

  <include file="$(find lidar_tracking)/launch/lidar_tracking.launch">
    <arg name="input_topic" value="$(arg input_topic)"/>
    <arg name="fixed_frame" value="$(arg fixed_frame)"/>
    <arg name="base_frame" value="$(arg base_frame)"/>
    <arg name="enable_roi" value="$(arg enable_roi)"/>
    <arg name="sensor_height" value="$(arg sensor_height)"/>
    <arg name="motion_model" value="$(arg motion_model)"/>
  </include>

  <node pkg="rosbag" type="play" name="rosbag_play" required="$(arg required)" output="screen" unless="$(arg loop)"
        args="--clock --quiet --rate=$(arg rate) --start=$(arg start) --delay=2 $(arg bag)"/>
  <node pkg="rosbag" type="play" name="rosbag_play" required="$(arg required)" output="screen" if="$(arg loop)"
        args="--clock --quiet --loop --rate=$(arg rate) --start=$(arg start) --delay=2 $(arg bag)"/>

  <node if="$(arg rviz)" pkg="rviz" type="rviz" name="rviz" args="-d $(find lidar_tracking)/rviz/lidar_tracking.rviz"/>
</launch>
