#!/usr/bin/env bash
# tactile-camera as a process: the simulator and a video file (and an image folder) streamed to tactile echo /
# tactile hz, several sensors in one process, diagnostics, a video that ends, --as-fast-as-consumed, and the
# errors for a missing device, a missing or unreadable file and a bad source.
set -u
bin="$1"
tmp="${TACTILE_TEST_TMP:-/tmp/camera-streams}"
rm -rf "$tmp"; mkdir -p "$tmp"
fail() { echo "FAIL: $*"; [ -f "$tmp/camera.log" ] && tail -20 "$tmp/camera.log"; exit 1; }
pids=()
cleanup() { for p in "${pids[@]}"; do kill "$p" 2>/dev/null; done; wait 2>/dev/null; }
trap cleanup EXIT

# A 2 s clip of one simulated episode, made by the simulator's own tool.
"$bin/tactile" sim video -o "$tmp/clip.avi" --class making_contact --episodes 1 --size 320x240 -q > /dev/null \
  || fail "tactile sim video"
mkdir -p "$tmp/frames"
"$bin/tactile" sim sheet -o "$tmp/frames" --class stable --columns 2 --tile-width 160 > /dev/null || fail "tactile sim sheet"

# Three sensors in one process: the simulator, the video (looped) and a folder of images.
"$bin/tactile" camera --sensor left=sim:stable+making_contact,size=320x240 \
  --sensor right=video:"$tmp/clip.avi",loop=1 --sensor pics=images:"$tmp/frames",loop=1,fps=10 \
  > "$tmp/camera.log" 2>&1 & pids+=($!)

yaml=$(timeout 60 "$bin/tactile" echo tactile/left/image_raw --once --no-arr) || fail "echo left"
echo "$yaml" | head -12
echo "$yaml" | grep -q "frame_id: left_optical" || fail "left frame_id"
echo "$yaml" | grep -q "^encoding: bgr8" || fail "left encoding"
echo "$yaml" | grep -q "^width: 320" || fail "left width"
echo "$yaml" | grep -q "^height: 240" || fail "left height"
sec=$(echo "$yaml" | grep -m1 "sec:" | sed 's/.*sec: *//')
now=$(date +%s)
[ "$sec" -gt $((now - 60)) ] && [ "$sec" -le $((now + 1)) ] || fail "left stamp $sec is not the capture time (now $now)"

yaml=$(timeout 60 "$bin/tactile" echo tactile/right/image_raw --once --no-arr) || fail "echo right"
echo "$yaml" | grep -q "frame_id: right_optical" || fail "right frame_id"
echo "$yaml" | grep -q "^width: 320" || fail "right width"
yaml=$(timeout 60 "$bin/tactile" echo tactile/pics/image_raw --once --no-arr) || fail "echo pics"
echo "$yaml" | grep -q "frame_id: pics_optical" || fail "pics frame_id"

for s in left right; do
  hz=$(timeout 60 "$bin/tactile" hz tactile/$s/image_raw -n 2) || fail "hz $s"
  echo "$s: $hz" | tail -1
  rate=$(echo "$hz" | grep -Eo "average rate: [0-9.]+" | tail -1 | awk '{print $3}')
  # Loose: the nominal rate is 30 Hz; a loaded CI machine may run slower, never wildly faster.
  awk -v r="$rate" 'BEGIN { exit !(r > 3 && r < 60) }' || fail "$s rate $rate Hz"
done

diag=$(timeout 60 "$bin/tactile" echo diagnostics --count 12) || fail "echo diagnostics"
echo "$diag" | grep -q "^process: camera" || fail "diagnostics process"
for s in left right pics; do echo "$diag" | grep -q "^sensor: $s" || fail "diagnostics of $s"; done
echo "$diag" | grep -q "name: dropped_frames" || fail "diagnostics dropped_frames counter"
echo "$diag" | grep -q "name: late_frames" || fail "diagnostics late_frames counter"
kill "${pids[0]}"; wait "${pids[0]}" 2>/dev/null
grep -q "sensor 'right': video" "$tmp/camera.log" || fail "camera log"

# A video without loop ends, and so does the process (exit 0), having sent all 60 frames.
timeout 60 "$bin/tactile-camera" --sensor once=video:"$tmp/clip.avi" --rate 120 > "$tmp/once.log" 2>&1 \
  || fail "video without loop did not end cleanly: $(cat "$tmp/once.log")"
grep -q "sensor 'once': 60 frames" "$tmp/once.log" || fail "video frames: $(cat "$tmp/once.log")"

# As fast as consumed: a reliable reader gets every frame of the file, in order.
"$bin/tactile-camera" --sensor fast=video:"$tmp/clip.avi" --as-fast-as-consumed > "$tmp/fast.log" 2>&1 & pids+=($!)
out=$(timeout 60 "$bin/tactile" echo tactile/fast/image_raw --count 60 --qos reliable --no-arr) || fail "echo fast"
[ "$(echo "$out" | grep -c "frame_id: fast_optical")" = 60 ] || fail "as-fast-as-consumed delivered $(echo "$out" | grep -c fast_optical) of 60"
timeout 30 tail --pid="${pids[1]}" -f /dev/null || fail "as-fast-as-consumed process did not end"
wait "${pids[1]}" || fail "as-fast-as-consumed process did not end cleanly"
grep -q "sensor 'fast': 60 frames" "$tmp/fast.log" || fail "fast log: $(cat "$tmp/fast.log")"

# Errors: clear, naming the device or file, exit 1 (2 for a bad source spec).
err=$("$bin/tactile-camera" --sensor left=v4l2:/dev/video97 2>&1); rc=$?
[ $rc = 1 ] || fail "missing device exit $rc"
echo "$err" | grep -q "/dev/video97" || fail "missing device message: $err"
err=$("$bin/tactile-camera" --sensor left=video:"$tmp/none.mp4" 2>&1); rc=$?
[ $rc = 1 ] || fail "missing file exit $rc"
echo "$err" | grep -q "$tmp/none.mp4' does not exist" || fail "missing file message: $err"
echo "not a video" > "$tmp/junk.mp4"
err=$("$bin/tactile-camera" --sensor left=video:"$tmp/junk.mp4" 2>&1); rc=$?
[ $rc = 1 ] || fail "unreadable file exit $rc"
echo "$err" | grep -q "junk.mp4' is not a readable video" || fail "unreadable file message: $err"
err=$("$bin/tactile-camera" --sensor left=sim:flying 2>&1); rc=$?
[ $rc = 2 ] || fail "bad source exit $rc"
echo "$err" | grep -q "'flying' is not a contact event class" || fail "bad source message: $err"
err=$("$bin/tactile-camera" --sensor left=sim --sensor left=sim 2>&1); rc=$?
[ $rc = 2 ] || fail "duplicate sensor exit $rc"
"$bin/tactile-camera" --help | grep -q "as-fast-as-consumed" || fail "--help"
echo PASS
