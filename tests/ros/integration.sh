#!/usr/bin/env bash
# Runs roscore on a free loopback port, stwp_ros_waypoints and the replay test against it,
# then stops both. Usage: integration.sh <stwp_ros_waypoints> <ros_integration_test>.
# Nothing here leaves 127.0.0.1; every wait is bounded.
set -euo pipefail
node_bin=$1
test_bin=$2
work=$(mktemp -d)
port=$(/usr/bin/python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
export ROS_MASTER_URI=http://127.0.0.1:${port} ROS_IP=127.0.0.1 ROS_HOME=$work ROS_LOG_DIR=$work/log
unset ROS_HOSTNAME
core_pid=""
node_pid=""
cleanup() {
  [ -n "$node_pid" ] && kill "$node_pid" 2>/dev/null || true
  [ -n "$core_pid" ] && kill -INT -- "-$core_pid" 2>/dev/null || true
  for _ in $(seq 50); do
    { [ -z "$core_pid" ] || ! kill -0 "$core_pid" 2>/dev/null; } && break
    sleep 0.1
  done
  [ -n "$core_pid" ] && kill -KILL -- "-$core_pid" 2>/dev/null || true
  rm -rf "$work"
}
trap cleanup EXIT
# roscore's Python must be Debian's (the ROS modules live there), whatever python3 PATH finds.
setsid /usr/bin/python3 /usr/bin/roscore -p "$port" > "$work/roscore.log" 2>&1 &
core_pid=$!
for _ in $(seq 100); do
  /usr/bin/python3 -c "import xmlrpc.client as x; x.ServerProxy('$ROS_MASTER_URI').getPid('/t')" \
    > /dev/null 2>&1 && break
  sleep 0.1
done
"$node_bin" __name:=stwp_ros_waypoints _generator:=st-wp _rate:=10 > "$work/node.log" 2>&1 &
node_pid=$!
status=0
timeout 180 "$test_bin" || status=$?
if [ "$status" -ne 0 ]; then
  echo "---- node log"; tail -n 40 "$work/node.log" || true
  echo "---- roscore log"; tail -n 20 "$work/roscore.log" || true
fi
exit "$status"
