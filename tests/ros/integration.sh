#!/usr/bin/env bash
# Runs stwp-run on an office episode (the reference), then roscore on a free loopback port,
# stwp_ros_waypoints and the replay test against it, then stops both.
# Usage: integration.sh <stwp_ros_waypoints> <ros_integration_test> <stwp-run>.
# Nothing here leaves 127.0.0.1; every wait is bounded.
set -euo pipefail
node_bin=$1
test_bin=$2
run_bin=$3
work=$(mktemp -d)
port=$(/usr/bin/python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
export ROS_MASTER_URI=http://127.0.0.1:${port} ROS_IP=127.0.0.1 ROS_HOME=$work ROS_LOG_DIR=$work/log
unset ROS_HOSTNAME
core_pid=""
node_pid=""
cleanup() {
  [ -n "$node_pid" ] && kill -INT -- "-$node_pid" 2>/dev/null || true
  for _ in $(seq 50); do
    { [ -z "$node_pid" ] || ! kill -0 "$node_pid" 2>/dev/null; } && break
    sleep 0.1
  done
  [ -n "$node_pid" ] && kill -KILL -- "-$node_pid" 2>/dev/null || true
  [ -n "$core_pid" ] && kill -INT -- "-$core_pid" 2>/dev/null || true
  for _ in $(seq 50); do
    { [ -z "$core_pid" ] || ! kill -0 "$core_pid" 2>/dev/null; } && break
    sleep 0.1
  done
  [ -n "$core_pid" ] && kill -KILL -- "-$core_pid" 2>/dev/null || true
  rm -rf "$work"
}
trap cleanup EXIT
# The episode replayed to the node: cell office_n5_v0.5, episode 0, seed 1, every obstacle
# moving from t = 0; ST-WP with the straight-to-subgoal local planner.
timeout 120 "$run_bin" --obstacles 5 --speed 0.5 --trigger-range 0 --episode 0 --seed 1 \
  --generator st-wp --local straight --time-limit 12 --out "$work/run" > "$work/run.log" 2>&1 || {
  echo "stwp-run failed:"; cat "$work/run.log"; exit 1; }
head -n 1 "$work/run.log"
export STWP_RUN_TRACE=$work/run/trace.json
# roscore's Python must be Debian's (the ROS modules live there), whatever python3 PATH finds.
setsid /usr/bin/python3 /usr/bin/roscore -p "$port" > "$work/roscore.log" 2>&1 &
core_pid=$!
for _ in $(seq 100); do
  /usr/bin/python3 -c "import xmlrpc.client as x; x.ServerProxy('$ROS_MASTER_URI').getPid('/t')" \
    > /dev/null 2>&1 && break
  sleep 0.1
done
# The node as a ROS user starts it: the package stwp_ros (make_package.sh) found on
# ROS_PACKAGE_PATH, and roslaunch with the launch snippet of docs/ros.md.
pkg_dir=$("$(dirname "$0")/../../experiments/ros_waypoints/make_package.sh" "$node_bin" "$work/pkgs")
export ROS_PACKAGE_PATH=$work/pkgs
found=$(/usr/bin/python3 -c 'import rospkg; print(rospkg.RosPack().get_path("stwp_ros"))')
if [ "$found" != "$pkg_dir" ]; then
  echo "rospkg finds stwp_ros at '$found', not $pkg_dir"; exit 1
fi
cat > "$work/waypoints.launch" <<'LAUNCH'
<launch>
  <node name="stwp_ros_waypoints" pkg="stwp_ros" type="stwp_ros_waypoints" output="screen">
    <param name="generator" value="st-wp"/>
    <param name="rate" value="10"/>
    <!-- Module options by name, at their defaults for ST-WP (sub_wp is another arm), so the
         subgoals still match stwp-run's: the node must read and apply them. -->
    <rosparam>
      st_wp: {backend_budget_s: 0.5, frontend: {graph: {frame_points: [[1, 0], [-1, 3.5], [-1, -3.5]]}}}
      sub_wp: {spacing: 2.5}
    </rosparam>
  </node>
</launch>
LAUNCH
setsid /usr/bin/python3 /usr/bin/roslaunch "$work/waypoints.launch" > "$work/node.log" 2>&1 &
node_pid=$!
status=0
timeout 180 "$test_bin" || status=$?
expected="module options by name: st_wp.backend_budget_s=0.5, st_wp.frontend.graph.frame_points=[1:0,-1:3.5,-1:-3.5], sub_wp.spacing=2.5"
# A misspelt module option stops a node at start (exit 2), naming it and the nearest name.
if [ "$status" -eq 0 ]; then
  bad_status=0
  bad=$(timeout 60 "$node_bin" __name:=stwp_misspelt _st_wp/ceres/max_iteration:=3 2>&1) || bad_status=$?
  if [ "$bad_status" -ne 2 ] || ! grep -qF "nearest known: st_wp.ceres.max_iterations" <<< "$bad"; then
    echo "a misspelt module option: exit $bad_status (expected 2 naming the nearest option):"
    echo "$bad" | tail -n 5
    status=1
  fi
fi
# The node's stdout is a pipe (buffered until it exits); rosout's log has every ROS_INFO now.
if [ "$status" -eq 0 ] && ! grep -rqF "$expected" "$work/node.log" "$ROS_LOG_DIR"; then
  echo "the node did not report the module options of the launch file ($expected)"
  status=1
fi
if [ "$status" -ne 0 ]; then
  echo "---- node log"; tail -n 40 "$work/node.log" || true
  echo "---- roscore log"; tail -n 20 "$work/roscore.log" || true
fi
exit "$status"
