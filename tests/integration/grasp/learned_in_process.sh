#!/usr/bin/env bash
# tactile-grasp --in-process --perception models: the contact experiment's closed loop finds the surface of the
# bottle with the shipped classifier (making_contact from rendered, tracked images), lifts it and holds it; the
# report names the learned source and no stand-in banner; two runs give the same report (lock-step, seeded);
# a missing model file is a clear error.
set -u
bin="$1"
models="$2"
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
fail() { echo "FAIL: $*"; [ -f "$out/a/report.md" ] && sed -n 1,40p "$out/a/report.md"; exit 1; }
run() {
  "$bin/tactile-grasp" contact --in-process --perception models --objects bottle --trials 1 \
    --classifier-model "$models/lstm.tnn" --predictor-model "$models/pixelmotionnet.tnn" -o "$out/$1" > "$out/$1.log" 2>&1
}
run a || fail "tactile-grasp exited $?: $(tail -5 "$out/a.log")"
r="$out/a/report.md"
grep -q "Event source: \*\*learned: lstm@" "$r" || fail "the report does not name the learned source"
grep -q "STAND-IN" "$r" && fail "a learned run carries the stand-in banner"
grep -Eq '^\| With \(closed loop\) \| 1 \|' "$r" || fail "closed loop did not lift the bottle with the shipped models"
[ -s "$out/a/contact_closed_loop.png" ] || fail "no trial plot"
run b || fail "second run exited $?"
diff -q "$r" "$out/b/report.md" > /dev/null || fail "two runs differ: $(diff "$r" "$out/b/report.md" | head -5)"
"$bin/tactile-grasp" contact --in-process --perception models --classifier-model "$out/none.tnn" -o "$out/c" \
  > "$out/c.log" 2>&1
rc=$?
[ $rc -ne 0 ] || fail "a missing model file was accepted"
grep -q "none.tnn" "$out/c.log" || fail "the error does not name the missing file: $(cat "$out/c.log")"
echo PASS
