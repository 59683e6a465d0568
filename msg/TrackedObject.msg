# One tracked road user. All geometry is expressed in the frame of the enclosing
# TrackedObjectArray header (the fixed frame, e.g. odom), so velocities are over ground.
# The simulator and dataset readers use the same message for ground truth.

# Class labels (same values as DetectedObject).
uint8 CLASS_UNKNOWN=0
uint8 CLASS_CAR=1
uint8 CLASS_TRUCK=2
uint8 CLASS_BUS=3
uint8 CLASS_CYCLIST=4
uint8 CLASS_PEDESTRIAN=5
# Ground truth only: a region that must not be scored (KITTI DontCare).
uint8 CLASS_DONT_CARE=255

# Track states.
uint8 STATE_TENTATIVE=0   # born, not yet matched often enough to be trusted
uint8 STATE_CONFIRMED=1   # matched in this sweep and trusted
uint8 STATE_COASTING=2    # confirmed, but missed in this sweep: the pose is a prediction

# Track id: stable over the track's life and never reused within a run.
uint32 id

# One of the CLASS_* constants and its confidence in [0, 1].
uint8 label
float32 label_confidence

# Oriented box: pose.position is the box centre; pose.orientation a rotation about z by yaw.
geometry_msgs/Pose pose
# Box size in metres: x = length (along heading), y = width, z = height.
geometry_msgs/Vector3 dimensions
# Heading in radians about z, in (-pi, pi]; same angle as pose.orientation.
float64 yaw
# Covariance of the centre position (x, y, z), row-major 3x3, m^2.
float64[9] position_covariance

# Velocity of the box centre over ground, m/s, and its covariance (row-major 3x3, (m/s)^2).
geometry_msgs/Vector3 velocity
float64[9] velocity_covariance
# Velocity relative to the ego vehicle (object velocity minus the ego's velocity at the
# object's position), expressed in the same frame, m/s.
geometry_msgs/Vector3 velocity_relative

# Yaw rate (rad/s) and its variance; 0 with has_yaw_rate = false when the model has none.
bool has_yaw_rate
float64 yaw_rate
float64 yaw_rate_variance

# Acceleration over ground, m/s^2, when the motion model estimates it.
bool has_acceleration
geometry_msgs/Vector3 acceleration

# Seconds since the track was born, number of sweeps it was matched in, and the number of
# consecutive sweeps it has been missed (0 when matched in this sweep).
float64 age
uint32 hits
uint32 consecutive_misses

# One of the STATE_* constants.
uint8 state
