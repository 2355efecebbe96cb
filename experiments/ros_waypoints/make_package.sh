#!/usr/bin/env bash
# Makes the ROS 1 package stwp_ros for a built node: DIR/stwp_ros/package.xml and a symlink to
# the binary, so that with DIR on ROS_PACKAGE_PATH `rospack find stwp_ros`, roslaunch
# (<node pkg="stwp_ros" type="stwp_ros_waypoints"/>) and rosrun find it.
# Usage: make_package.sh <stwp_ros_waypoints binary> <DIR>
set -euo pipefail
bin=$(readlink -f "$1")
dir=$2/stwp_ros
[ -x "$bin" ] || { echo "make_package.sh: $1 is not an executable" >&2; exit 2; }
mkdir -p "$dir"
cp "$(dirname "$0")/package.xml" "$dir/package.xml"
ln -sfn "$bin" "$dir/stwp_ros_waypoints"
echo "$dir"
