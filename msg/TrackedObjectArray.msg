# All tracks after one sweep. header.stamp is the sweep's stamp, header.frame_id the fixed frame.
std_msgs/Header header
TrackedObject[] objects
