#!/usr/bin/env bash
# The frame-time benchmark for a machine with a hardware GPU: trivial, raymarch (64 uniform and
# 64 equiangular steps) and dobashi2002 at each preset, 1920x1080, on stage, window and lamp;
# 3 warm-up and 20 timed frames each, by the wall clock around submit and wait (airlight bench
# presets). Prints the adapter and a table, and writes both as JSON and Markdown.
#
#   cargo build --release -p airlight          # beforehand (minutes)
#   tools/device-bench.sh [BINARY] [OUT_DIR]   # BINARY: target/release/airlight,
#                                              # OUT_DIR: $OUT, else bench-out
#
# Time only (no reference at 1080p: the errors are in docs/results.md at the scenes' sizes).
# AIRLIGHT_BENCH_SIZE=WxH, AIRLIGHT_BENCH_FRAMES and AIRLIGHT_BENCH_WARMUP override the size
# and the frames (the test suite runs it small); the whole run is stopped after 8 minutes.
set -euo pipefail
cd "$(dirname "$0")/.."
bin="${1:-target/release/airlight}"
out="${2:-${OUT:-bench-out}}"
size="${AIRLIGHT_BENCH_SIZE:-1920x1080}"
frames="${AIRLIGHT_BENCH_FRAMES:-20}"
warmup="${AIRLIGHT_BENCH_WARMUP:-3}"
if [ ! -x "$bin" ]; then
    echo "error: $bin is not an executable; build it first: cargo build --release -p airlight" >&2
    exit 1
fi
case "$size" in
    *x*) width="${size%x*}"; height="${size#*x}" ;;
    *) echo "error: AIRLIGHT_BENCH_SIZE must be WxH, got $size" >&2; exit 1 ;;
esac
mkdir -p "$out"
if command -v nvidia-smi >/dev/null 2>&1; then
    nvidia-smi --query-gpu=name,driver_version,memory.total --format=csv,noheader || true
fi
timeout 480 "$bin" bench presets scenes/stage.toml scenes/window.toml scenes/lamp.toml \
    --width "$width" --height "$height" --qualities interactive,high,exact --steps 64 \
    --warmup "$warmup" --frames "$frames" --no-errors --json "$out/device-bench.json" \
    | tee "$out/device-bench.md"
echo "wrote $out/device-bench.json and $out/device-bench.md" >&2
