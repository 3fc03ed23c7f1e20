#!/usr/bin/env bash
# run.sh BUILD_DIR SOURCE_DIR: installs the build's libraries and headers (component dev) into a scratch prefix,
# builds tests/integration/install/consumer against it with find_package(tactile), and runs it on the shipped
# LSTM. Nothing outside the scratch folder is written.
set -eu
build="$1" src="$2"
tmp="${TACTILE_TEST_TMP:-/tmp/install-test-$$}"
rm -rf "$tmp"; mkdir -p "$tmp/scratch"
cmake --install "$build" --prefix "$tmp/prefix" --component dev > "$tmp/install.log"
[ -f "$tmp/prefix/lib/cmake/tactile/tactileConfig.cmake" ] || { echo "FAIL: no tactileConfig.cmake installed"; exit 1; }
if ls "$tmp/prefix/bin" > /dev/null 2>&1; then echo "FAIL: the dev component installed programs"; exit 1; fi
generator=(); command -v ninja > /dev/null && generator=(-G Ninja)
# Only the installed prefix: the build tree must not be what satisfies find_package.
cmake -S "$src/tests/integration/install/consumer" -B "$tmp/build" "${generator[@]}" -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_PREFIX_PATH="$tmp/prefix" -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF > "$tmp/configure.log" 2>&1 ||
  { tail -30 "$tmp/configure.log"; echo "FAIL: configuring the consumer"; exit 1; }
grep -q "$tmp/prefix/lib/cmake/tactile" "$tmp/build/CMakeCache.txt" ||
  { grep tactile_DIR "$tmp/build/CMakeCache.txt"; echo "FAIL: tactile not found in the installed prefix"; exit 1; }
cmake --build "$tmp/build" > "$tmp/build.log" 2>&1 || { tail -30 "$tmp/build.log"; echo "FAIL: building the consumer"; exit 1; }
out=$("$tmp/build/consumer" "$src/models/lstm.tnn" "$tmp/scratch") || { echo "$out"; echo "FAIL: consumer"; exit 1; }
echo "$out"
for part in "nn: lstm, 7 classes" "dataset: wrote and read back 1 window" "dds: field message round trip"; do
  grep -qF "$part" <<< "$out" || { echo "FAIL: consumer did not print '$part'"; exit 1; }
done
echo PASS
