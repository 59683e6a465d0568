"""The in-memory form every reader produces and bagio writes: one converted sequence."""
from dataclasses import dataclass, field
from typing import Callable, Dict, List, Optional

import numpy as np

# Class values of lidar_tracking/TrackedObject (kept here so readers need no ROS import).
CLASS_UNKNOWN, CLASS_CAR, CLASS_TRUCK, CLASS_BUS, CLASS_CYCLIST, CLASS_PEDESTRIAN = 0, 1, 2, 3, 4, 5
CLASS_DONT_CARE = 255
CLASS_NAMES = {0: "unknown", 1: "car", 2: "truck", 3: "bus", 4: "cyclist", 5: "pedestrian",
               255: "dont_care"}

# Per-point labels of include/lidar_tracking/point_types.h.
LABEL_NONE, LABEL_GROUND, LABEL_STATIC, LABEL_OBJECT_BASE = 0, 1, 2, 1000

# Structured dtype of one point of /points (the simulator's field layout: 24 bytes).
POINT_DTYPE = np.dtype([("x", "<f4"), ("y", "<f4"), ("z", "<f4"), ("intensity", "<f4"),
                        ("ring", "<u2"), ("_pad", "<u2"), ("label", "<u4")])


@dataclass
class Box:
    """A ground-truth box in the lidar frame of its sweep (centre, not bottom)."""
    track_id: int
    label: int
    x: float
    y: float
    z: float
    yaw: float
    length: float
    width: float
    height: float


@dataclass
class Frame:
    index: int                 # frame number in the dataset
    stamp: float               # seconds
    T_odom_base: np.ndarray    # 4x4
    load_points: Callable[[], np.ndarray]  # -> structured POINT_DTYPE array in the lidar frame
    boxes: List[Box] = field(default_factory=list)
    dont_care: List[tuple] = field(default_factory=list)  # image boxes (x1, y1, x2, y2), pixels


@dataclass
class CameraInfo:
    width: int
    height: int
    K: List[float]
    P: List[float]
    R: List[float]
    D: List[float]


@dataclass
class Sequence:
    name: str
    dataset: str
    T_base_lidar: np.ndarray
    frames: List[Frame]
    T_base_camera: Optional[np.ndarray] = None   # camera_front, optical axes (z forward)
    camera: Optional[CameraInfo] = None
    info: Dict = field(default_factory=dict)     # goes to /ground_truth/info as JSON
