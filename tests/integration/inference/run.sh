#!/usr/bin/env bash
# run.sh CASE BIN_DIR TEST_BIN_DIR SOURCE_DIR: one integration case of the inference services, real processes on
# DDS (ctest runs it in its own domain and network namespace). Outputs are read with `tactile echo --json`
# (Cyclone DDS) and checked by check.js. Models: random weights from inference-make-test-models.
set -u
case_name="$1" bin="$2" tbin="$3" src="$4"
tmp="${TACTILE_TEST_TMP:-/tmp/inference-$$}/$case_name"
rm -rf "$tmp"; mkdir -p "$tmp"
pids=()
cleanup() { for p in "${pids[@]}"; do kill "$p" 2>/dev/null; done; wait 2>/dev/null; }
trap cleanup EXIT
fail() { echo "FAIL ($case_name): $*"; for f in "$tmp"/*.log; do [ -f "$f" ] && { echo "--- $f"; tail -20 "$f"; }; done; exit 1; }
check() { node "$src/check.js" "$@" || fail "check $*"; }
echo_json() {  # echo_json TOPIC TYPE COUNT FILE: background echo, pid in $!
  timeout 30 "$bin/tactile" echo "$1" --type "$2" --json ${3:+--count $3} > "$4" 2> "$4.err" &
}
EV=tactile_msgs/msg/ContactEvent
DIAG=tactile_msgs/msg/Diagnostics
"$tbin/inference-make-test-models" "$tmp/models" > /dev/null || fail "making test models"
M="$tmp/models"

start_classifier() {  # extra args; pid in $clf
  "$bin/tactile-classifier" -m "$M/lstm.tnn" --diagnostics-period 200 "$@" > "$tmp/classifier.log" 2>&1 &
  clf=$!; pids+=($clf)
}

case "$case_name" in
classifier_events)
  # Two sensors in one process; 60 fields at 30 Hz each: the window is ready at field 22 (12 frames at stride 2),
  # then an event every 2nd field: 22, 24, ..., 58 = 19 events per sensor.
  # Sent at 10 Hz of wall clock (stamps 30 Hz), as in every case that counts events exactly: the fields are best
  # effort with a history of 5, which a classifier starved of CPU for 5 periods of 30 Hz overruns.
  start_classifier -s left,right
  echo_json tactile/left/events $EV 19 "$tmp/left.jsonl"; e1=$!
  echo_json tactile/right/events $EV 19 "$tmp/right.jsonl"; e2=$!
  echo_json diagnostics $DIAG "" "$tmp/diag.jsonl"; d=$!; pids+=($d)
  "$tbin/inference-field-pub" -s left,right -n 60 --wall-rate 10 --settle 1 --linger 0.8 > "$tmp/pub.log" 2>&1 || fail "publisher"
  wait $e1 || fail "left echo (got $(wc -l < "$tmp/left.jsonl") events)"
  wait $e2 || fail "right echo (got $(wc -l < "$tmp/right.jsonl") events)"
  sleep 0.5; kill $d 2>/dev/null
  check events "$tmp/left.jsonl" left 19
  check events "$tmp/right.jsonl" right 19
  # The same input on both sensors: the same events.
  diff <(sed 's/"sensor":"[a-z]*"//' "$tmp/left.jsonl") <(sed 's/"sensor":"[a-z]*"//' "$tmp/right.jsonl") > /dev/null ||
    fail "left and right events differ for the same fields"
  # The fields are best effort (sensor QoS): on a saturated machine the transport can lose one, which the
  # subscriber counts as `lost` (SAMPLE_LOST). Every field is accepted or counted lost, never dropped silently.
  for s in left right; do
    check diag "$tmp/diag.jsonl" classifier $s window_accepted+lost=60 windows=19 skipped_busy=0 inference_failed=0
    check diag "$tmp/diag.jsonl" classifier $s level=0 "message~classifying:" "forward_count>=1"
  done
  ;;
classifier_faults)
  # 90 fields: 30 not sent, 35 sent twice, 40 stamped 0.1 s too old, a 0.5 s gap before 50, 70 with a NaN (dropped
  # by message validation), 85.. a 20x20 grid (the model reads 30x30). Events (cadence over accepted fields):
  # 22 24 26 28, 31 33 35 37 39, 42 44 46 48, then the window restarts at 50: 72 74 ... 84 = 20 events.
  # Window pushes: 88 fields that pass validation + 1 duplicate = 89; accepted 89 - 1 dup - 1 old - 5 grid = 82.
  start_classifier -s left
  echo_json tactile/left/events $EV "" "$tmp/events.jsonl"; e=$!; pids+=($e)
  echo_json diagnostics $DIAG "" "$tmp/diag.jsonl"; d=$!; pids+=($d)
  "$tbin/inference-field-pub" -s left -n 90 --wall-rate 10 --settle 1 --linger 1 --drop 30 --duplicate 35 --back 40:0.1 \
    --gap 50:0.5 --nan 70 --grid-at 85 > "$tmp/pub.log" 2>&1 || fail "publisher"
  kill $e $d 2>/dev/null; wait $e $d 2>/dev/null
  check events "$tmp/events.jsonl" left 20
  check diag "$tmp/diag.jsonl" classifier left window_accepted=82 window_duplicate=1 window_out_of_order=1 \
    window_reset_gap=1 window_wrong_grid=5 window_invalid=0 "window_interpolated_frames>=1" windows=20
  check diag "$tmp/diag.jsonl" classifier left level=1 "message~gap of 0.5"
  check diag "$tmp/diag.jsonl" classifier left level=2 "message~the model reads 30x30"
  node -e 'const l=require("fs").readFileSync(process.argv[1],"utf8").trim().split("\n").map(JSON.parse)
    .filter(m=>m.process==="classifier");const m=l[l.length-1];
    if(m.rejected!==1){console.log("FAIL: rejected "+m.rejected+", expected 1 (the NaN field)");process.exit(1)}
    console.log("ok: NaN field rejected by validation")' "$tmp/diag.jsonl" || fail "NaN rejection"
  # The window restarted: the first event after the gap covers fields 50..72 only.
  node -e 'const l=require("fs").readFileSync(process.argv[1],"utf8").trim().split("\n").map(JSON.parse);
    const ns=t=>BigInt(t.sec)*1000000000n+BigInt(t.nanosec);const e=l[13];
    const t50=1700000000n*1000000000n+BigInt(Math.round(50e9/30))+500000000n;
    if(ns(e.window_start)!==t50){console.log("FAIL: event 13 starts at "+ns(e.window_start)+", expected "+t50);process.exit(1)}
    console.log("ok: first event after the gap starts at field 50")' "$tmp/events.jsonl" || fail "restart"
  ;;
classifier_determinism)
  # The same fields (with a missing one, so interpolation is exercised) give the same events on two runs; a
  # different stream gives different events (so this check can fail). The fields are best effort (sensor QoS): on
  # a saturated machine the transport can lose one more than the publisher drops, and the classifier then
  # interpolates another gap. The comparison needs two runs whose classifier accepted every field sent (its last
  # Diagnostics); a pair with a loss is run again (at most 3 pairs), so a real difference still fails.
  run_once() {  # seed out; returns 1 if the classifier accepted fewer fields than were sent
    start_classifier -s left
    echo_json tactile/left/events $EV 19 "$2"; local e=$!
    echo_json diagnostics $DIAG "" "$2.diag.jsonl"; local d=$!; pids+=($d)
    "$tbin/inference-field-pub" -s left -n 60 --seed "$1" --drop 33 --settle 1 --linger 0.5 > "$tmp/pub.log" 2>&1 ||
      fail "publisher"
    wait $e || fail "echo (got $(wc -l < "$2") events)"
    sleep 0.4; kill $d 2>/dev/null; wait $d 2>/dev/null
    kill $clf; wait $clf 2>/dev/null
    local sent; sent=$(sed -n 's/^sent \([0-9]*\) fields per sensor$/\1/p' "$tmp/pub.log")
    [ -n "$sent" ] || fail "publisher log: $(cat "$tmp/pub.log")"
    node "$src/check.js" diag-last "$2.diag.jsonl" classifier left "window_accepted=$sent" > /dev/null
  }
  for attempt in 1 2 3; do
    run_once 1 "$tmp/run1.jsonl" && run_once 1 "$tmp/run2.jsonl" && break
    echo "note: a classifier run lost a field (best effort); running the pair again"
    [ $attempt = 3 ] && fail "the classifier lost fields in 3 pairs of runs"
  done
  run_once 2 "$tmp/run3.jsonl" || true  # a loss only makes it differ more
  check events "$tmp/run1.jsonl" left 19
  cmp -s "$tmp/run1.jsonl" "$tmp/run2.jsonl" || { diff "$tmp/run1.jsonl" "$tmp/run2.jsonl" | head; fail "two runs differ"; }
  cmp -s "$tmp/run1.jsonl" "$tmp/run3.jsonl" && fail "a different input gave identical events"
  echo "ok: two runs gave byte-identical events ($(wc -l < "$tmp/run1.jsonl") lines)"
  # The predictor too: predicted fields and forecasts. The fields are best effort (sensor QoS): on a saturated
  # machine the transport can lose one more than the publisher drops, which the predictor counts as `lost` and
  # which changes its window. The comparison needs two runs that lost nothing; a pair with a loss is run again
  # (at most 3 pairs), so a real difference still fails.
  predict_once() {  # out-prefix; returns 1 if the predictor counted a lost field
    "$bin/tactile-predictor" -m "$M/pixelmotionnet.tnn" -c "$M/lstm.tnn" --diagnostics-period 200 -s left \
      > "$tmp/predictor.log" 2>&1 &
    local pr=$!; pids+=($pr)
    echo_json tactile/left/forecast tactile_msgs/msg/ContactForecast 19 "$1.forecast.jsonl"; local e1=$!
    echo_json tactile/left/predicted tactile_msgs/msg/PredictedFields 19 "$1.predicted.jsonl"; local e2=$!
    echo_json diagnostics $DIAG "" "$1.diag.jsonl"; local d=$!; pids+=($d)
    "$tbin/inference-field-pub" -s left -n 60 --drop 33 --settle 1 --linger 0.5 > "$tmp/pub.log" 2>&1 || fail "publisher"
    wait $e1 || fail "forecast echo (got $(wc -l < "$1.forecast.jsonl"))"
    wait $e2 || fail "predicted echo (got $(wc -l < "$1.predicted.jsonl"))"
    sleep 0.4; kill $d 2>/dev/null; wait $d 2>/dev/null
    kill $pr; wait $pr 2>/dev/null
    # The last Diagnostics of the run (the counters are cumulative) must say lost = 0.
    node "$src/check.js" diag-last "$1.diag.jsonl" predictor left lost=0 > /dev/null
  }
  for attempt in 1 2 3; do
    predict_once "$tmp/p1" && predict_once "$tmp/p2" && break
    echo "note: a predictor run lost a field (best effort); running the pair again"
    [ $attempt = 3 ] && fail "the predictor lost fields in 3 pairs of runs"
  done
  cmp -s "$tmp/p1.forecast.jsonl" "$tmp/p2.forecast.jsonl" || fail "two predictor runs gave different forecasts"
  cmp -s "$tmp/p1.predicted.jsonl" "$tmp/p2.predicted.jsonl" || fail "two predictor runs gave different predicted fields"
  echo "ok: two predictor runs gave byte-identical forecasts and predicted fields"
  ;;
classifier_parity)
  # Through DDS the service computes exactly what the model computes offline on the same window, resampled the
  # way training reads a dataset sample: 4 windows of 30 fields, each after a 0.5 s gap (the window restarts), an
  # event on every field once ready (--every 1): fields 22..29 of each window; the one at field 29 must match.
  # Sent at 10 Hz of wall clock (stamps 30 Hz): the fields are best effort with a history of 5, and a classifier
  # starved of CPU for 5 periods of 30 Hz under ctest -j loses one (31 events; a CI run failed that way).
  "$tbin/inference-offline" windows "$tmp/win" --count 4 || fail "writing windows"
  "$tbin/inference-offline" classify "$M/lstm.tnn" "$tmp"/win/w0.csv "$tmp"/win/w1.csv "$tmp"/win/w2.csv \
    "$tmp"/win/w3.csv > "$tmp/offline.jsonl" || fail "offline classification"
  start_classifier -s left --every 1
  echo_json tactile/left/events $EV 32 "$tmp/events.jsonl"; e=$!
  "$tbin/inference-field-pub" -s left -n 120 --csv "$tmp"/win/w0.csv --csv "$tmp"/win/w1.csv --csv "$tmp"/win/w2.csv \
    --csv "$tmp"/win/w3.csv --gap 30:0.5,60:0.5,90:0.5 --wall-rate 10 --settle 1 --linger 0.5 > "$tmp/pub.log" 2>&1 ||
    fail "publisher"
  wait $e || fail "echo (got $(wc -l < "$tmp/events.jsonl") events)"
  check events "$tmp/events.jsonl" left 32
  node -e '
    const fs=require("fs");const rd=f=>fs.readFileSync(f,"utf8").trim().split("\n").map(JSON.parse);
    const off=rd(process.argv[1]), ev=rd(process.argv[2]);
    const ns=t=>BigInt(t.sec)*1000000000n+BigInt(t.nanosec);
    for(let k=0;k<4;++k){
      const n=30*k+29, t=1700000000n*1000000000n+BigInt(Math.round(n*1e9/30))+BigInt(k)*500000000n;
      const e=ev.find(m=>ns(m.window_end)===t);
      if(!e){console.log(`FAIL: no event ends at field ${n} (${t})`);process.exit(1)}
      if(e.class_id!==off[k].class_id){console.log(`FAIL: window ${k}: class ${e.class_id}, offline ${off[k].class_id}`);process.exit(1)}
      for(let c=0;c<7;++c) if(Math.abs(e.probabilities[c]-off[k].probabilities[c])>1e-6){
        console.log(`FAIL: window ${k} class ${c}: ${e.probabilities[c]} vs offline ${off[k].probabilities[c]}`);process.exit(1)}
    }
    console.log("ok: the 4 service events equal the offline classification of the same windows");
  ' "$tmp/offline.jsonl" "$tmp/events.jsonl" || fail "parity"
  ;;
shipped_models)
  # The default model paths, with the models training ships (skipped until they are committed).
  root="${TACTILE_SOURCE_DIR:-$src/../../..}"
  [ -f "$root/models/lstm.tnn" ] || { echo "SKIP: no shipped $root/models/lstm.tnn yet"; exit 77; }
  cd "$root"
  "$bin/tactile-classifier" -s left --diagnostics-period 200 > "$tmp/classifier.log" 2>&1 & clf=$!; pids+=($clf)
  # The shipped model's N_in decides how many of the 60 fields fill a window: (N_in - 1) * 2 + 1 fields, then
  # an event every 2nd field (N_in 12: 19 events over 22 periods).
  for _ in $(seq 100); do grep -q "N_in [0-9]" "$tmp/classifier.log" && break; sleep 0.1; done
  nin=$(grep -o "N_in [0-9]*" "$tmp/classifier.log" | head -1 | cut -d' ' -f2)
  [ -n "$nin" ] || fail "classifier log has no N_in: $(cat "$tmp/classifier.log")"
  span=$(( (nin - 1) * 2 )); nev=$(( (60 - span - 1) / 2 + 1 ))
  echo_json tactile/left/events $EV $nev "$tmp/events.jsonl"; e=$!
  "$tbin/inference-field-pub" -s left -n 60 --wall-rate 10 --settle 1 --linger 0.5 > "$tmp/pub.log" 2>&1 ||
    fail "publisher"
  wait $e || fail "echo (got $(wc -l < "$tmp/events.jsonl") events)"
  check events "$tmp/events.jsonl" left $nev lstm@ $span
  kill $clf; wait $clf 2>/dev/null
  if [ -f "$root/models/pixelmotionnet.tnn" ]; then
    "$bin/tactile-predictor" -s left > "$tmp/predictor.log" 2>&1 & pr=$!; pids+=($pr)
    echo_json tactile/left/forecast tactile_msgs/msg/ContactForecast 5 "$tmp/forecast.jsonl"; e=$!
    echo_json tactile/left/predicted tactile_msgs/msg/PredictedFields 5 "$tmp/predicted.jsonl"; e2=$!
    "$tbin/inference-field-pub" -s left -n 40 --settle 1 --linger 0.5 > "$tmp/pub.log" 2>&1 || fail "publisher 2"
    wait $e || fail "forecast echo"
    wait $e2 || fail "predicted echo"
    np=$(grep -o "N_p [0-9]*" "$tmp/predictor.log" | head -1 | cut -d' ' -f2)
    check forecast "$tmp/forecast.jsonl" left "$np"
    check predicted "$tmp/predicted.jsonl" left "$np" 30 30
  fi
  ;;
predictor_forecast)
  # PixelMotionNet (N_in 10, trained horizons 5) + LSTM (N_in 12): the window needs 12 frames -> 19 outputs.
  "$bin/tactile-predictor" -m "$M/pixelmotionnet.tnn" -c "$M/lstm.tnn" --diagnostics-period 200 -s left \
    > "$tmp/predictor.log" 2>&1 & pr=$!; pids+=($pr)
  echo_json tactile/left/predicted tactile_msgs/msg/PredictedFields 19 "$tmp/predicted.jsonl"; e1=$!
  echo_json tactile/left/forecast tactile_msgs/msg/ContactForecast 19 "$tmp/forecast.jsonl"; e2=$!
  echo_json diagnostics $DIAG "" "$tmp/diag.jsonl"; d=$!; pids+=($d)
  # Sent at 10 Hz of wall clock (stamps 30 Hz): a window every 200 ms, so a machine busy with other tests does not
  # make the predictor skip one (skipped_busy=0 below; at 30 Hz, a window every 66 ms, that is the likely cause of
  # this test's one failure under ctest -j 2).
  "$tbin/inference-field-pub" -s left -n 60 --wall-rate 10 --settle 1 --linger 0.8 > "$tmp/pub.log" 2>&1 ||
    fail "publisher"
  wait $e1 || fail "predicted echo (got $(wc -l < "$tmp/predicted.jsonl"))"
  wait $e2 || fail "forecast echo (got $(wc -l < "$tmp/forecast.jsonl"))"
  sleep 0.4; kill $d 2>/dev/null
  check predicted "$tmp/predicted.jsonl" left 5 30 30
  check forecast "$tmp/forecast.jsonl" left 5
  check diag "$tmp/diag.jsonl" predictor left window_accepted=60 windows=19 inference_failed=0 skipped_busy=0
  check diag "$tmp/diag.jsonl" predictor left level=0 "message~forecasting:" "forward_count>=1"
  kill $pr; wait $pr 2>/dev/null
  # Predicted fields only, N_p 3.
  "$bin/tactile-predictor" -m "$M/pixelmotionnet.tnn" --no-forecast -p 3 -s right > "$tmp/predictor2.log" 2>&1 &
  pr=$!; pids+=($pr)
  echo_json tactile/right/predicted tactile_msgs/msg/PredictedFields 19 "$tmp/predicted2.jsonl"; e1=$!
  "$tbin/inference-field-pub" -s right -n 60 --wall-rate 10 --settle 1 --linger 0.5 > "$tmp/pub.log" 2>&1 ||
    fail "publisher 2"
  wait $e1 || fail "predicted echo 2 (got $(wc -l < "$tmp/predicted2.jsonl"))"
  check predicted "$tmp/predicted2.jsonl" right 3 30 30
  grep -q "forecast off" "$tmp/predictor2.log" || fail "predictor did not say the forecast is off"
  ;;
service_errors)
  expect() {  # expect RC TEXT command...
    local rc=$1 text=$2; shift 2
    "$@" > "$tmp/out.log" 2>&1; local got=$?
    [ $got = "$rc" ] || fail "'$*' exited $got, expected $rc: $(cat "$tmp/out.log")"
    grep -qF -- "$text" "$tmp/out.log" || fail "'$*' did not say '$text': $(cat "$tmp/out.log")"
  }
  expect 1 "classifier model '$tmp/none.tnn' does not exist" "$bin/tactile-classifier" -m "$tmp/none.tnn"
  mkdir -p "$tmp/empty"
  ( cd "$tmp/empty" && TACTILE_MODELS_DIR= timeout 10 "$bin/tactile-classifier" > "$tmp/out.log" 2>&1 ); [ $? = 1 ] &&
    grep -qF "classifier model 'models/lstm.tnn' (relative to $tmp/empty" "$tmp/out.log" ||
    fail "default path error: $(cat "$tmp/out.log")"
  # TACTILE_MODELS_DIR: a relative default found there (the process then runs; stop it after it started).
  ( cd "$tmp/empty" && TACTILE_MODELS_DIR="$M" timeout -s INT 2 "$bin/tactile-classifier" > "$tmp/out.log" 2>&1 )
  grep -q "model lstm@" "$tmp/out.log" || fail "TACTILE_MODELS_DIR not used: $(cat "$tmp/out.log")"
  expect 2 "is not a classifier" "$bin/tactile-classifier" -m "$M/pixelmotionnet.tnn"
  head -c 1000 "$M/lstm.tnn" > "$tmp/cut.tnn"
  expect 2 "cut.tnn" "$bin/tactile-classifier" -m "$tmp/cut.tnn"
  expect 2 "--every" "$bin/tactile-classifier" -m "$M/lstm.tnn" --every 0
  expect 2 "bad-name!" "$bin/tactile-classifier" -m "$M/lstm.tnn" -s 'bad-name!'
  expect 2 "sensor 'left' given twice" "$bin/tactile-classifier" -m "$M/lstm.tnn" -s left,left
  expect 2 "max gap" "$bin/tactile-classifier" -m "$M/lstm.tnn" --max-gap 0.01
  expect 1 "predictor model '$tmp/none.tnn' does not exist" "$bin/tactile-predictor" -m "$tmp/none.tnn"
  expect 2 "not a predictor" "$bin/tactile-predictor" -m "$M/lstm.tnn" -c "$M/lstm.tnn"
  expect 2 "horizons" "$bin/tactile-predictor" -m "$M/pixelmotionnet.tnn" -p 5000
  echo "ok: errors name the bad value"
  ;;
*) fail "unknown case" ;;
esac
echo PASS
