#!/usr/bin/env bash
# Creates (once) the evaluation venv in <repo>/.venv: Debian's /usr/bin/python3 with its site
# packages visible (rospy, rosbag, numpy, scipy, pandas, matplotlib come from apt), plus the
# field's MOT metric libraries from PyPI. --no-deps keeps pip from pulling numpy 2.x, which would
# break Debian's pandas. Idempotent: exits quickly when the pinned versions are already there.
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
VENV=${VENV:-$ROOT/.venv}
MOTMETRICS_VERSION=1.4.0
TRACKEVAL_VERSION=1.3.0

if [ -x "$VENV/bin/python" ] && "$VENV/bin/python" - <<PY 2>/dev/null
import importlib.metadata as m
assert m.version("motmetrics") == "$MOTMETRICS_VERSION"
assert m.version("trackeval") == "$TRACKEVAL_VERSION"
PY
then
  echo "setup_venv: $VENV ready (motmetrics $MOTMETRICS_VERSION, trackeval $TRACKEVAL_VERSION)"
  exit 0
fi
echo "setup_venv: creating $VENV"
/usr/bin/python3 -m venv --system-site-packages "$VENV"
"$VENV/bin/pip" install -q --disable-pip-version-check --no-deps \
  "motmetrics==$MOTMETRICS_VERSION" "trackeval==$TRACKEVAL_VERSION"
"$VENV/bin/python" -c "import motmetrics, trackeval, rosbag, pandas; print('setup_venv: ok')"
