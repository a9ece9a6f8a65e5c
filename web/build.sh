#!/usr/bin/env bash
# Builds the web page's renderer into web/pkg/ (airlight_web.js and airlight_web_bg.wasm).
# Needs the wasm32-unknown-unknown target (rustup target add wasm32-unknown-unknown) and
# wasm-bindgen-cli 0.2.130 (cargo install wasm-bindgen-cli --version 0.2.130). Then serve web/
# with any static server, e.g. `python3 -m http.server -d web 8000`, and open
# http://localhost:8000/ in a browser with WebGPU.
#
#   web/build.sh --dist [DIR]   also writes a self-contained folder to host (default web/dist):
#                               index.html, pkg/ (the page for WebGPU alone) and pkg-webgl2/
#                               (the page with wgpu's WebGL2 back end too, which the page loads
#                               only where the browser has no WebGPU: it is 2.5x larger), the
#                               wasm optimised for size by wasm-opt (Binaryen's npm package,
#                               `npm ci` in web/ first), the sizes printed. Serve DIR as it is;
#                               the scenes are inside the wasm.
#
#   AIRLIGHT_WEB_PROFILE=dev web/build.sh   builds with the dev profile, as the web test does:
#                               the page's work is in its shaders, and the host's build scripts
#                               and proc-macros are the test build's own (a cold build of the
#                               page takes half the time of a release one); --dist always builds
#                               `release`.
set -euo pipefail
cd "$(dirname "$0")/.."
profile="${AIRLIGHT_WEB_PROFILE:-release}"
if [ "${1:-}" = "--dist" ]; then profile=release; fi
cargo build --locked --profile "$profile" --target wasm32-unknown-unknown -p airlight-web
out="$profile"
if [ "$profile" = dev ]; then out=debug; fi
wasm-bindgen --target web --no-typescript --out-dir web/pkg "target/wasm32-unknown-unknown/$out/airlight_web.wasm"
ls -l web/pkg

if [ "${1:-}" = "--dist" ]; then
    dist="${2:-web/dist}"
    opt=web/node_modules/binaryen/bin/wasm-opt
    if [ ! -x "$opt" ]; then
        echo "error: $opt is missing: run \`npm ci\` in web/ (Binaryen's package is a dependency)" >&2
        exit 1
    fi
    tmp="$(mktemp -d)"
    trap 'rm -rf "$tmp"' EXIT
    cp web/index.html "$tmp/"
    size() { wc -c < "$1" | tr -d ' '; }
    gz() { gzip -9 -c "$1" | wc -c | tr -d ' '; }
    # pkg-webgl2/: the build above (WebGPU and WebGL2); pkg/: WebGPU alone.
    bindgen_out="$tmp/bindgen"
    place() {
        mkdir -p "$tmp/$1"
        cp "$bindgen_out/airlight_web.js" "$tmp/$1/"
        # -Oz: size first; the features are those rustc's wasm32 target emits by default.
        node "$opt" -Oz --enable-bulk-memory --enable-nontrapping-float-to-int --enable-sign-ext \
            --enable-mutable-globals --enable-reference-types --enable-multivalue \
            "$bindgen_out/airlight_web_bg.wasm" -o "$tmp/$1/airlight_web_bg.wasm"
        echo "$1: wasm $(size "$bindgen_out/airlight_web_bg.wasm") bytes ($(gz "$bindgen_out/airlight_web_bg.wasm") gzipped) -> $(size "$tmp/$1/airlight_web_bg.wasm") bytes ($(gz "$tmp/$1/airlight_web_bg.wasm") gzipped) after wasm-opt -Oz"
        rm -rf "$bindgen_out"
    }
    wasm-bindgen --target web --no-typescript --out-dir "$bindgen_out" "target/wasm32-unknown-unknown/release/airlight_web.wasm"
    place pkg-webgl2
    cargo build --locked --release --target wasm32-unknown-unknown -p airlight-web --no-default-features
    wasm-bindgen --target web --no-typescript --out-dir "$bindgen_out" "target/wasm32-unknown-unknown/release/airlight_web.wasm"
    place pkg
    rm -rf "$dist"
    mkdir -p "$(dirname "$dist")"
    chmod 755 "$tmp"
    mv "$tmp" "$dist"
    trap - EXIT
    echo "wrote $dist: serve it as it is (python3 -m http.server -d $dist 8000)"
fi
