<!-- make demo: the pipeline on simulated time plus a monitor that prints a line per sweep.
     scripts/run_demo.sh plays the bag against it and stops it once the bag has drained. -->
<launch>
  <arg name="out_dir"/>
  <param name="use_sim_time" value="true"/>
  <include file="$(find lidar_tracking)/launch/lidar_tracking.launch"/>
  <node pkg="lidar_tracking" type="demo_monitor.py" name="demo_monitor" output="screen">
    <param name="out_dir" value="$(arg out_dir)"/>
  </node>
</launch>
