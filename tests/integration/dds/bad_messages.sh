#!/usr/bin/env bash
# The Fast DDS subscriber drops and counts inconsistent DisplacementFields from a Cyclone writer, keeps
# receiving the good ones, and reports the rejections in Diagnostics.
set -u
bin="$1"; here="$2"
out=$(mktemp -d); trap 'rm -rf "$out"' EXIT
"$bin/tactile-echo" diagnostics --json -n 50 --wait 20 > "$out/diag" 2>"$out/diag.err" & echo_pid=$!
"$here/field-sink" --expect 12 --timeout 40 > "$out/sink" 2>"$out/sink.err" & sink_pid=$!
sleep 1
"$here/bad-publisher" 12 || { echo "bad publisher failed"; exit 1; }
wait $sink_pid; sink_rc=$?
sleep 1; kill $echo_pid 2>/dev/null; wait $echo_pid 2>/dev/null
echo "sink: $(cat "$out/sink")"; echo "sink log (rate-limited):"; cat "$out/sink.err"
[ $sink_rc -eq 0 ] || { echo "FAIL: the sink did not get exactly the 12 good fields"; exit 1; }
grep -q "good=12 rejected=12 " "$out/sink" || { echo "FAIL: expected 12 rejected"; exit 1; }
grep -q '"rejected":12' "$out/diag" || { echo "FAIL: Diagnostics never reported rejected=12"; tail -3 "$out/diag"; cat "$out/diag.err"; exit 1; }
lines=$(grep -c "dropped an invalid message" "$out/sink.err")
[ "$lines" -le 4 ] || { echo "FAIL: $lines log lines for 12 bad messages in <1 s: not rate-limited"; exit 1; }
echo "PASS"
