#!/usr/bin/env bash
# The live node against the offline run of the same bag: its own roscore on a
# free port, `rosbag play` of a short simulated bag at 1x, the node's odometry
# recorded with `rosbag record`; same frame count, same poses (within a few
# mm), nothing dropped, a map in the run folder.
#   live_vs_offline.sh HYLIVO OUT_DIR [DURATION_S] [FRONTEND]
set -euo pipefail
hylivo=$1
out=$2
duration=${3:-6}
frontend=${4:-sd}
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
py=/usr/bin/python3
rm -rf "$out"
mkdir -p "$out"
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done
  for p in "${pids[@]}"; do wait "$p" 2>/dev/null || true; done
}
trap cleanup EXIT

"$hylivo" sim --scenario steady --duration "$duration" --seed 3 --out "$out/seq" >"$out/sim.log" 2>&1
"$hylivo" run --config "$out/seq/config.yaml" --bag "$out/seq/sequence.bag" --frontend "$frontend" \
  --out "$out/offline" --quiet

port=$($py -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
export ROS_MASTER_URI="http://127.0.0.1:$port" ROS_IP=127.0.0.1 ROS_HOME="$out/ros_home" ROS_LOG_DIR="$out/ros_log"
roscore -p "$port" >"$out/roscore.log" 2>&1 &
pids+=($!)
for _ in $(seq 100); do
  $py -c 'import rosgraph, sys; sys.exit(0 if rosgraph.is_master_online() else 1)' 2>/dev/null && break
  sleep 0.2
done
$py -c 'import rosgraph, sys; sys.exit(0 if rosgraph.is_master_online() else 1)' || { echo "roscore did not start"; cat "$out/roscore.log"; exit 1; }

"$hylivo" ros --config "$out/seq/config.yaml" --frontend "$frontend" --out "$out/live" --idle-exit 4 \
  >"$out/node.log" 2>&1 &
node=$!
pids+=($node)
rosbag record -O "$out/recorded.bag" /hylivo/odometry /hylivo/cloud_registered >"$out/record.log" 2>&1 &
pids+=($!)
# Play once the node and the recorder have subscribed.
$py "$here/wait_subscribed.py" /imu /lidar /hylivo/odometry /hylivo/cloud_registered
rosbag play --quiet "$out/seq/sequence.bag" >"$out/play.log" 2>&1
wait "$node" || { echo "the node failed:"; cat "$out/node.log"; exit 1; }
sleep 1
kill -INT "${pids[2]}" 2>/dev/null || true
wait "${pids[2]}" 2>/dev/null || true
$py "$here/compare_live.py" "$out/offline" "$out/live" "$out/recorded.bag" "$out/seq/sequence.bag"
