#!/usr/bin/env bash
# Builds the web page's renderer into web/pkg/ (airlight_web.js and airlight_web_bg.wasm).
# Needs the wasm32-unknown-unknown target (rustup target add wasm32-unknown-unknown) and
# wasm-bindgen-cli 0.2.130 (cargo install wasm-bindgen-cli --version 0.2.130). Then serve web/
# with any static server, e.g. `python3 -m http.server -d web 8000`, and open
# http://localhost:8000/ in a browser with WebGPU.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --locked --release --target wasm32-unknown-unknown -p airlight-web
wasm-bindgen --target web --no-typescript --out-dir web/pkg target/wasm32-unknown-unknown/release/airlight_web.wasm
ls -l web/pkg
