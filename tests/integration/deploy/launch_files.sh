#!/usr/bin/env bash
# deploy/launch/*.yaml: each expands (--dry-run) to commands that are built programs; fingervision.yaml with
# source=video:FILE (a simulated session written by tactile-sim video) publishes images, fields, events and
# forecasts for the sensor; with the default V4L2 source and no such device, launch fails with a clear error.
set -u
bin="$1"
src="$2"
export PATH="$bin:$PATH"
out=$(mktemp -d)
pids=()
cleanup() { for p in "${pids[@]}"; do kill "$p" 2>/dev/null; wait "$p" 2>/dev/null; done; rm -rf "$out"; }
trap cleanup EXIT
fail() { echo "FAIL: $*"; [ -f "$out/launch.log" ] && tail -30 "$out/launch.log"; exit 1; }
for f in "$src"/deploy/launch/*.yaml; do
  tactile-launch "$f" --dry-run --set models="$src/models" > "$out/dry" 2>&1 || fail "$(basename "$f"): $(cat "$out/dry")"
  while read -r line; do
    prog=$(echo "$line" | awk '{print $2}')
    [ -x "$bin/$prog" ] || fail "$(basename "$f"): '$prog' is not a built program ($line)"
  done < "$out/dry"
done
tactile-sim video -o "$out/session.avi" -c making_contact -c stable -c translational_slip --episodes 1 -q \
  > "$out/sim.log" 2>&1 || fail "tactile-sim video: $(cat "$out/sim.log")"
tactile-launch "$src/deploy/launch/fingervision.yaml" --set "source=video:$out/session.avi,loop=1" \
  --set models="$src/models" --set sensor=right --duration 60 > "$out/launch.log" 2>&1 & pids+=($!)
got() { timeout 20 tactile-echo "$1" --json --once -w 15 2>/dev/null | head -c 400; }
got tactile/right/image_raw | grep -q '"encoding"' || fail "no image on tactile/right/image_raw"
got tactile/right/displacement | grep -q '"rows":30' || fail "no 30x30 field on tactile/right/displacement"
got tactile/right/events | grep -q '"class_name"' || fail "no event on tactile/right/events"
got tactile/right/forecast | grep -q '"class_ids"' || fail "no forecast on tactile/right/forecast"
kill -INT "${pids[0]}"; wait "${pids[0]}"; pids=()
# No camera on this machine's test namespace: the V4L2 default must fail clearly, not hang.
if [ ! -e /dev/video0 ]; then
  timeout 60 tactile-launch "$src/deploy/launch/fingervision.yaml" --set models="$src/models" > "$out/v4l2.log" 2>&1
  rc=$?
  [ $rc -ne 0 ] && [ $rc -ne 124 ] || fail "launch with a missing V4L2 device exited $rc"
  grep -q "/dev/video0' does not exist" "$out/v4l2.log" || fail "no clear error for the missing device: $(tail -5 "$out/v4l2.log")"
fi
echo PASS
