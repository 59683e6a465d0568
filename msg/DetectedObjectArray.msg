# All objects detected in one sweep. header.stamp is the sweep's stamp, header.frame_id the
# frame the boxes are expressed in (the sensor frame, as the cloud came in).
std_msgs/Header header
DetectedObject[] objects
