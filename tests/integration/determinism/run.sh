#!/usr/bin/env bash
# run.sh BIN_DIR COMPARE SOURCE_DIR: ~4 s of simulated camera images recorded once (tactile-record), then twice:
# a fresh tactile-displacement (and tactile-classifier when models/lstm.tnn exists) fed by tactile-replay of that
# recording, its fields (and events) recorded into runN.mcap. determinism-compare then requires: every image from
# the first field on has a field in each run (the images before it are the tracker's reference frames), the same
# stamps in both runs, and byte-identical payloads per header.stamp.
# Delivery: the services subscribe with the "sensor" preset (best effort, keep last 5) and have no QoS option, so
# the replay cannot be made reliable end to end. What makes every frame arrive here: 320x240 mono8 images (77 kB,
# few UDP fragments; 640x480 bgr8 lost most frames under load), --rate 0.5 (15 frames/s), --qos reliable on the
# writer side, --wait-for-subscribers. A lost frame is reported as a missing field, naming its stamp.
# DETERMINISM_PERTURB=1 sends a re-reference command to the displacement service in the middle of run 2: the test
# then fails naming the first differing field (how the test was checked to be able to fail).
set -u
bin="$1" compare="$2" src="$3"
tmp="${TACTILE_TEST_TMP:-/tmp/determinism-$$}"
rm -rf "$tmp"; mkdir -p "$tmp"
pids=()
cleanup() { for p in "${pids[@]}"; do kill "$p" 2>/dev/null; done; wait 2>/dev/null; }
trap cleanup EXIT
fail() { echo "FAIL: $*"; for f in "$tmp"/*.log; do [ -f "$f" ] && { echo "--- $f"; tail -15 "$f"; }; done; exit 1; }
stop() { kill -INT "$1" 2>/dev/null; wait "$1"; }  # a clean stop (recorder: summary written)

IMG=/tactile/left/image_raw FIELD=/tactile/left/displacement EVENTS=/tactile/left/events
model="$src/models/lstm.tnn"
topics=("$FIELD"); [ -f "$model" ] && topics+=("$EVENTS")

# 1. Record the camera once (from its first frame on: the simulator takes a while to start).
"$bin/tactile-camera" --sensor left=sim:making_contact+translational_slip,seed=3,size=320x240,encoding=mono8 > "$tmp/camera.log" 2>&1 &
cam=$!; pids+=($cam)
"$bin/tactile" echo "$IMG" --once --no-arr --wait 30 > /dev/null 2>&1 || fail "no camera image"
"$bin/tactile-record" -o "$tmp/images.mcap" --duration 4 "$IMG" > "$tmp/record-images.log" 2>&1 ||
  fail "recording the images"
stop $cam
"$bin/tactile-info" "$tmp/images.mcap" | tee "$tmp/images.info" | grep -E "image_raw|Messages" || fail "tactile-info"

# 2. Replay it twice into fresh services.
run_once() {  # run_once N
  local n=$1
  # With the simulated sensor's profile, as the launch files deploy it: a self-calibrating service spends its first
  # frames' time measuring the markers, and a best-effort reader may drop a different image in each run meanwhile.
  "$bin/tactile-displacement" --sensor left --hsv-rate 0 --sensor-profile fingervision-sim-320 > "$tmp/displacement$n.log" 2>&1 & local dsp=$!; pids+=($dsp)
  local clf=""
  if [ -f "$model" ]; then
    "$bin/tactile-classifier" -m "$model" -s left > "$tmp/classifier$n.log" 2>&1 & clf=$!; pids+=($clf)
  fi
  "$bin/tactile-record" -o "$tmp/run$n.mcap" "${topics[@]}" > "$tmp/record$n.log" 2>&1 & local r=$!; pids+=($r)
  sleep 3  # services up, recorder matched to their writers
  if [ "$n" = 2 ] && [ -n "${DETERMINISM_PERTURB:-}" ]; then
    ( sleep 3; "$bin/tactile" pub command tactile_msgs/msg/Command \
        "{target: displacement, sensor: left, verb: rereference}" --once > "$tmp/perturb.log" 2>&1 ) &
  fi
  "$bin/tactile-replay" "$tmp/images.mcap" --rate 0.5 --qos reliable --wait-for-subscribers 20 --delay 1 -q \
    > "$tmp/replay$n.log" 2>&1 || fail "replay $n"
  sleep 3  # the last fields and events arrive
  stop $r || fail "recording run $n"
  kill $dsp $clf 2>/dev/null; wait $dsp $clf 2>/dev/null
  "$bin/tactile-info" "$tmp/run$n.mcap" | grep -E "displacement|events" || fail "tactile-info run $n"
}
run_once 1
run_once 2

# 3. Compare.
# First the payloads (the first differing field), then that no frame went missing on the way.
"$compare" "$tmp/run1.mcap" "$tmp/run2.mcap" "$FIELD" || fail "displacement fields differ"
"$compare" "$tmp/run1.mcap" "$tmp/run2.mcap" "$FIELD" --expect "$tmp/images.mcap" "$IMG" > "$tmp/expect.out" ||
  { cat "$tmp/expect.out"; fail "images without a field"; }
grep -v "^ok:" "$tmp/expect.out"
if [ -f "$model" ]; then
  "$compare" "$tmp/run1.mcap" "$tmp/run2.mcap" "$EVENTS" || fail "contact events differ"
else
  echo "note: no $model, contact events not compared"
fi
echo PASS
