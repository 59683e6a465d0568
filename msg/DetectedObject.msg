# One object found in a single lidar sweep (output of the clustering + boxes stage).
# All geometry is expressed in the frame of the enclosing DetectedObjectArray header.

# Class labels (shared with TrackedObject).
uint8 CLASS_UNKNOWN=0
uint8 CLASS_CAR=1
uint8 CLASS_TRUCK=2
uint8 CLASS_BUS=3
uint8 CLASS_CYCLIST=4
uint8 CLASS_PEDESTRIAN=5

# Detection id: unique within one run of the node, never reused (it is not a track id).
uint32 id

# One of the CLASS_* constants, and the classifier's confidence in it, in [0, 1].
uint8 label
float32 label_confidence

# Oriented box. pose.position is the box centre (not its bottom); pose.orientation is a pure
# rotation about z by the box heading (yaw). For detections the heading is ambiguous by 180 deg.
geometry_msgs/Pose pose
# Box size in metres: x = length (along heading), y = width, z = height.
geometry_msgs/Vector3 dimensions

# Bird's-eye footprint of the cluster (convex polygon, counter-clockwise), z = box bottom.
geometry_msgs/Polygon footprint
# Mean of the cluster's points.
geometry_msgs/Point centroid
# Number of lidar points in the cluster.
uint32 num_points
