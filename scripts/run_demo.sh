#!/usr/bin/env bash
# make demo: generate the default scenario (unless BAG is given), play it through the pipeline
# headless and leave tracks.csv, summary.json and the log under the output folder $1.
set -euo pipefail
OUT=${1:-output/demo}
SCENARIO=${SCENARIO:-urban_intersection}
SEED=${SEED:-1}
DURATION=${DURATION:-20}
mkdir -p "$OUT"
OUT=$(cd "$OUT" && pwd)
BAG=${BAG:-$OUT/$SCENARIO-$SEED.bag}
if [ ! -f "$BAG" ]; then
  echo "demo: generating scenario '$SCENARIO' (seed $SEED, ${DURATION} s) -> $BAG"
  make_scenario --preset "$SCENARIO" --seed "$SEED" --duration "$DURATION" --out "$BAG"
fi
export ROS_MASTER_URI=http://localhost:${DEMO_ROS_PORT:-11411}
roscore -p "${DEMO_ROS_PORT:-11411}" > "$OUT/roscore.log" 2>&1 &
core=$!
trap 'kill $launch $core 2>/dev/null || true; wait 2>/dev/null || true' EXIT
for _ in $(seq 50); do rosparam list > /dev/null 2>&1 && break; sleep 0.2; done
roslaunch lidar_tracking demo.launch out_dir:="$OUT" > "$OUT/pipeline.log" 2>&1 &
launch=$!
# Show the monitor's per-sweep lines and every warning or error live.
tail -n +1 -f "$OUT/pipeline.log" --pid=$launch | grep --line-buffered -E "^ *(sweep|[0-9]+ )|summary:|outputs:|WARN|ERROR" &
# Play only once the nodelet manager listens to /points and the monitor to the tracks (a fixed
# wait after the monitor's first line could start the bag before the nodelets had loaded).
ready=0
for _ in $(seq 150); do
  if rostopic info /points 2>/dev/null | grep -q lidar_tracking_manager &&
     rostopic info /lidar_tracking/tracks 2>/dev/null | grep -q demo_monitor; then
    ready=1
    break
  fi
  sleep 0.2
done
[ "$ready" = 1 ] || echo "demo: WARN the pipeline did not come up within 30 s; playing anyway"
echo "demo: playing $BAG"
# -d 3: three seconds after advertising the bag's topics before the first message, for every
# subscriber to connect. rosbag's default 0.2 s lost the first sweep; 1 s still lost it on a
# loaded machine (a test run saw 49 of 50 sweeps at the monitor and 48 tracks messages).
rosbag play --clock --quiet -d 3 "$BAG" > "$OUT/rosbag_play.log" 2>&1
sleep 3  # let the last sweeps drain through the pipeline
kill -INT $launch 2>/dev/null || true
wait $launch 2>/dev/null || true
sleep 0.5
echo "demo: outputs in $OUT (tracks.csv, summary.json, pipeline.log)"
