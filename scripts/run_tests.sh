#!/usr/bin/env bash
# Runs every gtest and rostest of the package in the built workspace $1 and sums them up.
# Exit status is non-zero when any test fails (catkin_make run_tests alone always exits 0).
set -uo pipefail
WS=$1
ROOT=$(cd "$(dirname "$0")/.." && pwd)
cd "$WS" || exit 2
rm -rf build/test_results
echo "running tests (log: $WS/test.log)"
catkin_make run_tests -j2 > "$WS/test.log" 2>&1
status=$?
if [ $status -ne 0 ]; then
  tail -40 "$WS/test.log"
  echo "catkin_make run_tests failed with exit $status"
fi
# Python unit tests (readers, metric plumbing) in the evaluation venv; their JUnit XML is summed
# with the rest.
if bash "$ROOT/scripts/setup_venv.sh" >> "$WS/test.log" 2>&1; then
  "$ROOT/.venv/bin/python" -m pytest -q "$ROOT/test/python" -p no:cacheprovider \
    --junitxml="$WS/build/test_results/lidar_tracking/pytest.xml" >> "$WS/test.log" 2>&1 || status=1
else
  echo "could not set up the evaluation venv (scripts/setup_venv.sh): see $WS/test.log"
  status=1
fi
catkin_test_results build/test_results > "$WS/test_results.txt" 2>&1
ctr=$?
python3 "$ROOT/scripts/summarize_tests.py" build/test_results
sum=$?
if [ $ctr -ne 0 ] || [ $sum -ne 0 ] || [ $status -ne 0 ]; then
  grep -E "FAILURE|ERROR|\[  FAILED" "$WS/test.log" | head -30
  exit 1
fi
