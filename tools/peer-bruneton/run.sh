#!/usr/bin/env bash
# The peer of issue 13, timed beside airlight's sky: Bruneton's precomputed atmospheric
# scattering demo (https://github.com/ebruneton/precomputed_atmospheric_scattering, BSD-3),
# cloned at the commit measured, built with its Makefile's shader-include rule and this
# directory's timing harness (bench_main.cc, ours), and run under Xvfb on the machine's OpenGL
# (Mesa llvmpipe here). Nothing of the peer is kept in this repository.
#
#   tools/peer-bruneton/run.sh [WORK_DIR] [bench arguments...]
#
# Needs git, g++, freeglut3-dev, xvfb; network for the clone. The precomputation takes about a
# minute on a 2-vCPU machine's llvmpipe; then each size draws warm-up and timed frames of the
# demo's default view and prints `bruneton WxH min X ms median Y ms frames N`.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
work="${1:-/tmp/peer-bruneton}"
shift || true
commit=f4e347f5254c1dfb87c9f6df22284e9ebe0df50a
if [ ! -d "$work/.git" ]; then
    git clone -q https://github.com/ebruneton/precomputed_atmospheric_scattering "$work"
fi
cd "$work"
git checkout -q "$commit"
# The Makefile's rule: each GLSL file as a C++ raw string.
for f in atmosphere/definitions.glsl atmosphere/functions.glsl atmosphere/demo/demo.glsl; do
    n=$(basename "$f" .glsl)
    sed -e "1i const char ${n}_glsl[] = R\"***(" -e '$a )***";' \
        -e '/^\/\*/,/\*\/$/d' -e '/^ *\/\//d' -e '/^$/d' "$f" > "$f.inc"
done
flags="-Wall -pedantic -std=c++11 -I. -Iexternal -Iexternal/glad/include -O2"
mkdir -p output
g++ $flags atmosphere/model.cc atmosphere/demo/demo.cc text/text_renderer.cc external/glad/src/glad.cc \
    "$here/bench_main.cc" -pthread -ldl -lglut -lGL -o output/bench
unset LP_NUM_THREADS
if [ $# -eq 0 ]; then set -- --sizes 1024x576,1280x720,1920x1080 --frames 10 --warmup 2 --rounds 1; fi
xvfb-run -a -s "-screen 0 2560x1600x24" output/bench "$@"
