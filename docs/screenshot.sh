#!/bin/sh
# Screenshot of a recording in a headless Rerun viewer (Mesa's software Vulkan
# driver), taken once the viewer's start-up notifications have faded.
#   docs/screenshot.sh results/paper/recording.rrd docs/paper-run.png
# Needs: apt-get install mesa-vulkan-drivers; pip install rerun-sdk==0.36.3
set -eu
RRD=$1
OUT=$2
PORT=${PORT:-9977}
WAIT=${WAIT:-15}
# The pip package's `rerun` is a Python launcher; run the viewer binary itself so
# that stopping it stops the viewer.
BIN=$(python3 -c "import os, rerun_cli; print(os.path.join(os.path.dirname(rerun_cli.__file__), 'rerun'))")
VK_ICD_FILENAMES=/usr/share/vulkan/icd.d/lvp_icd.x86_64.json \
  "$BIN" "$RRD" --headless --renderer vulkan --window-size 1600x900 --port "$PORT" \
  >/dev/null 2>&1 &
VIEWER=$!
trap 'kill $VIEWER 2>/dev/null || true' EXIT
sleep "$WAIT"
python3 - "$PORT" "$OUT" <<'PY'
import os, sys
from rerun.experimental import ViewerClient
ViewerClient.connect(f"rerun+http://127.0.0.1:{sys.argv[1]}/proxy").save_screenshot(os.path.abspath(sys.argv[2]))
PY
echo "wrote $OUT"
