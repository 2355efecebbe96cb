#!/usr/bin/env bash
# Installs the Debian 12 ROS 1 packages that stwp_ros_waypoints (-DSTWP_BUILD_ROS=ON) and its
# integration test need, only those that are missing (idempotent; sudo when not root). Not
# part of ./install.sh: stwp itself needs no ROS.
set -euo pipefail
packages=(
  ros-core-dev             # roscpp, rosmaster/roscore, rosconsole, std_msgs
  libstd-msgs-dev
  libgeometry-msgs-dev
  libnav-msgs-dev
  libvisualization-msgs-dev
  libdiagnostic-msgs-dev
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install_ros.sh: all ROS packages present"
  exit 0
fi
sudo=""
[ "$(id -u)" -eq 0 ] || sudo="sudo"
echo "install_ros.sh: installing ${missing[*]}"
$sudo apt-get update -qq
DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y --no-install-recommends "${missing[@]}"
