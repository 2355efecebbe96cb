#!/usr/bin/env bash
# Installs the Debian ROS 1 packages, builds stwp with the ROS bridge in build-ros (benchmarks
# off) and runs the ros-labelled tests. Not part of tests/run_all.sh by default.
set -euo pipefail
cd "$(dirname "$0")/../.."
jobs=${STWP_JOBS:-$(nproc)}
./install.sh
./experiments/ros_waypoints/install_ros.sh
cmake -S . -B build-ros -DCMAKE_BUILD_TYPE=Release -DSTWP_BUILD_ROS=ON -DSTWP_BUILD_BENCHMARKS=OFF \
  ${STWP_ROS_CMAKE_ARGS:-} > /dev/null
cmake --build build-ros -j"$jobs" --target stwp_ros_waypoints ros_integration_test
ctest --test-dir build-ros -L ros --output-on-failure --timeout 300
