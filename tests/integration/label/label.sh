#!/usr/bin/env bash
# tactile label under Xvfb, driven by scripted keys against the simulated camera (over DDS), and against a
# local source without a window: the dataset file holds the labelled windows (counts, labels, the reaction
# delay), undo removes the last one, the window's picture is written.
set -u
bin="$1"
tmp="${TACTILE_TEST_TMP:-/tmp/label-test}"
rm -rf "$tmp"; mkdir -p "$tmp"
fail() { echo "FAIL: $*"; for f in "$tmp"/*.log; do echo "== $f"; tail -15 "$f"; done; exit 1; }
command -v xvfb-run > /dev/null || fail "xvfb-run is not installed (apt-get install xvfb xauth)"
pids=()
cleanup() { for p in "${pids[@]}"; do kill "$p" 2>/dev/null; done; wait 2>/dev/null; }
trap cleanup EXIT

"$bin/tactile" camera --sensor left=sim:stable+translational_slip,size=320x240,seed=5 > "$tmp/camera.log" 2>&1 &
pids+=($!)

# (--max-gap-ms 5000: a loaded test machine may pause the camera; the gap check itself is unit-tested.)
# Keys (stream seconds): stable, making_contact, undo (removes making_contact), translational_slip, rolling, quit.
keys="4@2.5,6@3.0,u@3.3,1@3.6,3@4.0,p@4.2,q@4.6"
cat > "$tmp/run.sh" <<EOS
#!/usr/bin/env bash
"$bin/tactile" label --sensor left -o "$tmp/labels.tds" --keys "$keys" --log "$tmp/actions.csv" \
  --screenshot "$tmp/window.png" --target 5 --object plastic_ball --max-gap-ms 5000 > "$tmp/label.log" 2>&1 &
label=\$!
# A picture of the real X display too, while the window is up (after the 3rd key).
for i in \$(seq 1 200); do grep -q "^label,translational_slip,1" "$tmp/actions.csv" 2>/dev/null && break; sleep 0.1; done
sleep 0.3
xwd -root -silent > "$tmp/display.xwd" 2>/dev/null
wait \$label
EOS
chmod +x "$tmp/run.sh"
timeout 90 xvfb-run -a -s "-screen 0 1400x900x24" "$tmp/run.sh" || fail "tactile label failed"
cat "$tmp/label.log" | tail -3
grep -q "labels.tds: 3 samples" "$tmp/label.log" || fail "summary line"
cat "$tmp/actions.csv"

info=$("$bin/tactile" dataset info "$tmp/labels.tds" --counts) || fail "dataset info"
echo "$info"
echo "$info" | grep -q "3 samples" || fail "3 samples in the file"
echo "$info" | grep -q "delay_frames: 3" || fail "delay metadata"
echo "$info" | grep -Eq "^stable +1 " || fail "stable count"
echo "$info" | grep -Eq "^translational_slip +1 " || fail "translational_slip count"
echo "$info" | grep -Eq "^rolling +1 " || fail "rolling count"
echo "$info" | grep -Eq "^making_contact +0 " || fail "undo of making_contact"

# Every saved window: 30 frames that end 3 frames (100 ms at 30 Hz) before the key press.
awk -F, '$1 == "label" && $3 == 1 {
  n++; if ($5 != $6 - 29 || $6 != $4 - 3) { print "bad window: " $0; bad = 1 } }
  END { exit (bad || n != 4) }' "$tmp/actions.csv" || fail "windows are not shifted by the delay"
grep -q "^undo,making_contact,1" "$tmp/actions.csv" || fail "undo row"
[ -s "$tmp/window.png" ] || fail "no screenshot"
[ -s "$tmp/display.xwd" ] || fail "no xwd of the display"

# A local source, no window, another delay: the windows end 6 frames before the key.
timeout 60 "$bin/tactile" label --source sim:rolling,size=320x240 --headless -o "$tmp/local.tds" --delay-ms 200 --max-gap-ms 5000 \
  --keys "3@2.2,3@2.6,q@3" --log "$tmp/local.csv" > "$tmp/local.log" 2>&1 || fail "local label"
grep -q "local.tds: 2 samples .*rolling=2" "$tmp/local.log" || fail "local summary"
awk -F, '$1 == "label" && $3 == 1 { n++; if ($6 != $4 - 6) bad = 1 } END { exit (bad || n != 2) }' "$tmp/local.csv" \
  || fail "local delay"
"$bin/tactile" label -o "$tmp/x.tds" --keys "9@1" > /dev/null 2>&1; [ $? = 2 ] || fail "bad --keys exit code"
echo PASS
