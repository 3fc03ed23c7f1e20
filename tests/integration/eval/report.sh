#!/usr/bin/env bash
# tactile-eval writes the report (Tables 1 and 2 on validation and held-out windows, accuracy per object, the
# copy-last and linear-extrapolation baselines, frame-1 MSE per class), its PNGs and the list of misclassified
# windows; tactile-sim describe tells what happens in a listed window and tracks it (--fields, --picture).
set -u
bin="$1"; models="$2"
tmp="${TACTILE_TEST_TMP:-/tmp/eval-test}"
rm -rf "$tmp"; mkdir -p "$tmp"
fail() { echo "FAIL: $*"; for f in "$tmp"/*.log; do echo "== $f"; tail -15 "$f"; done; exit 1; }
"$bin/tactile-dataset" -o "$tmp/d.tds" --source truth --per-class 10 --held-out-per-class 3 -q > "$tmp/dataset.log" 2>&1 ||
  fail "tactile-dataset"
# A second file of the same architecture is labelled by its file name.
cp "$models/pixelmotionnet.tnn" "$tmp/pmn_copy.tnn"
"$bin/tactile-eval" -d "$tmp/d.tds" -c "$models/lstm.tnn" -p "$models/pixelmotionnet.tnn" -p "$tmp/pmn_copy.tnn" -o "$tmp/out" \
  --timing-runs 2 --errors "$tmp/errors.csv" --window-mse "$tmp/windows.csv" > "$tmp/eval.log" 2>&1 || fail "tactile-eval"
r="$tmp/out/report.md"
for s in "## Table 1: classification, validation split" "## Table 1: classification, held-out objects" \
         "## Table 2: prediction, validation split" "## Table 2: prediction, held-out objects" \
         "Accuracy per object (held-out objects" "| linear extrapolation | MSE |" "| copy last frame | MSE |" "| mean of the last 3 frames | MSE |" \
         "Frame-1 MSE per class (validation split" "Frame-1 SSIM per class (held-out objects)" "| pixelmotionnet | MSE |" "| pmn_copy (pixelmotionnet) | MSE |"; do
  grep -qF "$s" "$r" || fail "report.md has no '$s'"
done
for p in confusion_lstm_validation confusion_lstm_held_out curves_lstm curves_pixelmotionnet strip_validation_0; do
  [ -s "$tmp/out/$p.png" ] || fail "no $p.png"
done
# Every held-out object of the dataset has a row; its accuracy is a percentage.
grep -E '^\| (tennis_ball|marker_pen|book_edge|phone_face|pencil_tip|walnut|glass_marble) \| [0-9]+ \| [0-9.]+ \|$' "$r" \
  > /dev/null || fail "no per-object rows: $(grep -A4 'Accuracy per object (held' "$r")"
# The error list agrees with the accuracy of Table 1 (validation + held-out windows).
head -1 "$tmp/errors.csv" | grep -qx 'model,split,object,seed,true,predicted,probability' || fail "errors.csv header"
n_err=$(($(wc -l < "$tmp/errors.csv") - 1))
expect=$(awk -F'|' '/^## Table 1/ { split($0, a, "("); n = a[2] + 0 }
  /^\| lstm \|/ && n { e += n - int($3 * n / 100 + 0.5); n = 0 } END { print e }' "$r")
[ "$n_err" = "$expect" ] || fail "errors.csv lists $n_err windows, Table 1 implies $expect"
# The per-window errors: one row per model and baseline and window; their mean is Table 2's.
head -1 "$tmp/windows.csv" | grep -qx 'model,split,class,object,seed,mse_1,mse_2,mse_3,mse_4,mse_5,ssim_1,ssim_2,ssim_3,ssim_4,ssim_5' ||
  fail "windows.csv header: $(head -1 "$tmp/windows.csv")"
n_val=$(sed -n 's/^## Table 2: prediction, validation split (\([0-9]*\) windows.*/\1/p' "$r")
[ "$(grep -c '^copy last frame,validation,' "$tmp/windows.csv")" = "$n_val" ] || fail "windows.csv: not $n_val copy-last rows"
[ "$(grep -c '^pixelmotionnet,held_out,' "$tmp/windows.csv")" -gt 0 ] || fail "windows.csv: no held-out rows"
mean=$(awk -F, '$1 == "pixelmotionnet" && $2 == "validation" { s += $6; n++ } END { printf "%.4f", s / n }' "$tmp/windows.csv")
table=$(awk -F'|' '/^## Table 2: prediction, validation/ { on = 1 } on && /^\| pixelmotionnet \| MSE/ { split($4, a, " "); print a[1]; exit }' "$r")
[ "$mean" = "$table" ] || fail "windows.csv frame-1 mean $mean, Table 2 says $table"
# describe: the episode of a window, and its tracking.
"$bin/tactile-sim" describe -c stable 12345 > "$tmp/describe.txt" 2> "$tmp/describe.log" || fail "describe"
grep -qE '^12345: stable on ' "$tmp/describe.txt" || fail "describe: $(cat "$tmp/describe.txt")"
"$bin/tactile-sim" describe -c stable 12345 --objects held_out --size 320x240 --fields --picture "$tmp/worst.png" \
  > "$tmp/fields.txt" 2> "$tmp/fields.log" || fail "describe --fields"
# frame, true max, true markers' max, tracked max (cell), RMS diff, vs markers, largest error (cell), counts, status
cell='\( *[0-9]+, *[0-9]+\)'
[ "$(grep -cE "^ +[0-9]+ +[0-9.]+ +[0-9.]+ +[0-9.]+ $cell +[0-9.]+ +[0-9.]+ +[0-9.]+ $cell +[0-9]+/[0-9]+/[0-9]+ +ok" \
    "$tmp/fields.txt")" -ge 25 ] ||
  fail "describe --fields: fewer than 25 tracked window frames: $(cat "$tmp/fields.txt")"
[ -s "$tmp/worst_12345.png" ] || fail "no worst-frame picture"
# --markers: per-marker verdicts of the worst frames (a row per marker off by > 1 px, with its check).
"$bin/tactile-sim" describe -c stable 12345 --objects held_out --size 320x240 --fields --markers 2 \
  > "$tmp/markers.txt" 2> "$tmp/markers.log" || fail "describe --markers"
grep -qE '^ +[0-9]+ +\([0-9.]+,[0-9.]+\) +[0-9-]+ +[01] +(tracked|filled|replaced|lost|refound|kept|trusted) ' \
  "$tmp/markers.txt" || fail "describe --markers: no marker rows: $(head -40 "$tmp/markers.txt")"
if "$bin/tactile-sim" describe -c nothing 1 > "$tmp/bad.txt" 2>&1; then fail "a bad class was accepted"; fi
grep -q "is not a class" "$tmp/bad.txt" || fail "bad class message: $(cat "$tmp/bad.txt")"
if "$bin/tactile-sim" describe -c stable 1 --picture x.png > "$tmp/bad2.txt" 2>&1; then fail "--picture without --fields"; fi
echo PASS
