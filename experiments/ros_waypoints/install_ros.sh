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
# apt-get's dry run lists what it would install: nothing means everything is present.
if ! apt-get install -s --no-install-recommends "${packages[@]}" 2>/dev/null | grep -q '^Inst '; then
  if dpkg-query -W "${packages[@]}" > /dev/null 2>&1; then
    echo "install_ros.sh: all ${#packages[@]} ROS packages present"
    exit 0
  fi
fi
sudo=""
[ "$(id -u)" -eq 0 ] || sudo="sudo"
echo "install_ros.sh: installing ${packages[*]} (and what they need)"
$sudo apt-get update -qq
DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y --no-install-recommends "${packages[@]}"
