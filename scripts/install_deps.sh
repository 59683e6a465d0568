#!/usr/bin/env bash
# Install everything lidar_tracking needs on Debian 12 from Debian's own packages.
# Idempotent: does nothing when all packages are already installed. Uses sudo when not root.
set -euo pipefail

PKGS=(
  ros-base-dev catkin libnodelet-dev libnodeletlib-dev libnodeletlib-tools
  libnodelet-topic-tools-dev pluginlib-dev libpcl-ros-dev libpcl-conversions-dev libpcl-dev
  libtf2-ros-dev libtf2-eigen-dev libtf2-sensor-msgs-dev libtf2-geometry-msgs-dev
  libvisualization-msgs-dev librviz-dev rviz python3-rostest librostest-dev librosbag-dev
  python3-rosbag python3-roslaunch python3-rosmaster rosout libopencv-dev libyaml-cpp-dev libeigen3-dev
  libcv-bridge-dev libimage-transport-dev libgtest-dev
  libdynamic-reconfigure-config-init-mutex-dev python3-dynamic-reconfigure
  python3-sensor-msgs python3-geometry-msgs python3-visualization-msgs python3-nav-msgs
  python3-std-msgs python3-tf2-msgs python3-tf2-ros python3-numpy python3-scipy
  python3-pandas python3-venv python3-matplotlib python3-sklearn python3-yaml
  libdiagnostic-updater-dev python3-diagnostic-msgs libnav-msgs-dev libdiagnostic-msgs-dev
  ros-message-generation ros-message-runtime python3-genmsg python3-gencpp rosbash
  python3-pytest
)

missing=()
for p in "${PKGS[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install_deps: all ${#PKGS[@]} Debian packages present"
  exit 0
fi
SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO="sudo"
echo "install_deps: installing ${#missing[@]} missing packages: ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
