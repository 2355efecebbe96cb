#!/usr/bin/env bash
# Installs the Debian ROS 1 packages, builds stwp with the ROS bridge and runs the ros-labelled
# tests. STWP_ROS_BUILD_DIR names an existing Release build to add the bridge to (only the
# bridge and its test are then compiled: tests/run_all.sh passes its own build); by default a
# separate build-ros (benchmarks off).
set -euo pipefail
cd "$(dirname "$0")/../.."
jobs=${STWP_JOBS:-$(nproc)}
./install.sh
./experiments/ros_waypoints/install_ros.sh
dir=${STWP_ROS_BUILD_DIR:-build-ros}
if [ -n "${STWP_ROS_BUILD_DIR:-}" ]; then
  cmake -S . -B "$dir" -DSTWP_BUILD_ROS=ON > /dev/null
else
  cmake -S . -B "$dir" -DCMAKE_BUILD_TYPE=Release -DSTWP_BUILD_ROS=ON -DSTWP_BUILD_BENCHMARKS=OFF \
    ${STWP_ROS_CMAKE_ARGS:-} > /dev/null
fi
cmake --build "$dir" -j"$jobs" --target stwp_ros_waypoints ros_integration_test stwp-run
ctest --test-dir "$dir" -L ros --output-on-failure --timeout 300
