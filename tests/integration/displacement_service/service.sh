#!/usr/bin/env bash
# tactile-displacement on the simulated camera: fields flow at camera rate with the source stamps, the
# re-reference command works, a wrong-size frame is reported and survived, a stopped camera becomes STALE.
set -u
bin="$1"
out=$(mktemp -d)
pids=()
cleanup() { kill "${pids[@]}" 2>/dev/null; wait 2>/dev/null; rm -rf "$out"; }
trap cleanup EXIT
fail() { echo "FAIL: $*"; echo "--- displacement log"; tail -20 "$out/dsp.log"; exit 1; }
"$bin/tactile-camera" --sensor left=sim:making_contact+translational_slip,seed=3 > "$out/cam.log" 2>&1 & cam=$!; pids+=($cam)
"$bin/tactile-displacement" --sensor left --hsv-rate 2 > "$out/dsp.log" 2>&1 & pids+=($!)
"$bin/tactile" echo diagnostics --json --wait 20 > "$out/diag" 2>/dev/null & pids+=($!)
"$bin/tactile" echo tactile/left/displacement --once --no-arr --wait 30 > /dev/null || fail "no fields"
hz=$("$bin/tactile" hz tactile/left/displacement -n 2) || fail "no fields"
echo "$hz"
echo "$hz" | grep -Eq "average rate: [0-9]+\.[0-9]+" || fail "hz"
f=$("$bin/tactile" echo tactile/left/displacement --once --json --full)
echo "$f" | python3 -c '
import json,sys
m=json.loads(sys.stdin.read())
assert m["rows"]==30 and m["cols"]==30, "grid"
assert len(m["dx"])==900 and len(m["dy"])==900, "sizes"
assert m["markers_expected"]>=100, "markers_expected %d" % m["markers_expected"]
assert m["markers_tracked"]>=0.5*m["markers_expected"], "tracked %d of %d" % (m["markers_tracked"], m["markers_expected"])
assert m["header"]["frame_id"]=="left_optical", m["header"]["frame_id"]
assert m["header"]["stamp"]["sec"]>1600000000, "stamp is the capture time"
print("field ok: %d/%d markers" % (m["markers_tracked"], m["markers_expected"]))
' || fail "field contents"
"$bin/tactile" echo tactile/left/displacement/hsv --once --no-arr | grep -q "encoding: bgr8" || fail "hsv picture"
"$bin/tactile" pub command tactile_msgs/msg/Command "{target: displacement, sensor: left, verb: rereference}" --once > /dev/null
sleep 3
grep -Eq '"name":"rereferences","value":[1-9]' "$out/diag" || fail "re-reference command not counted"
# A frame of the wrong size (the reference is 640x480): reported as a bad frame, fields keep coming.
"$bin/tactile" pub tactile/left/image_raw sensor_msgs/msg/Image \
  "{height: 2, width: 3, encoding: mono8, step: 3, data: [0, 0, 0, 0, 0, 0]}" --qos sensor -t 3 -r 10 > /dev/null
sleep 2
grep -Eq '"name":"bad_input","value":[1-9]' "$out/diag" || fail "bad frame not counted in Diagnostics"
"$bin/tactile" hz tactile/left/displacement -n 1 > /dev/null || fail "fields stopped after a bad frame"
# An inconsistent Image (data shorter than step*height) is dropped by validation and counted as rejected.
"$bin/tactile" pub tactile/left/image_raw sensor_msgs/msg/Image "{height: 2, width: 3, encoding: mono8, step: 3, data: [1]}" \
  --qos sensor -t 2 -r 10 > /dev/null
sleep 2
grep -Eq '"process":"displacement".*"rejected":[1-9]' "$out/diag" || fail "invalid image not rejected"
kill $cam; wait $cam 2>/dev/null
sleep 3
grep -Eq '"process":"displacement","sensor":"left","level":3' "$out/diag" || fail "no STALE after the camera stopped"
echo PASS
