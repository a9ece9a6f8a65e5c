//! The web page as a user sees it: built for wasm32 (`web/build.sh`), opened in headless
//! Chromium with WebGPU on SwiftShader (`web/test.mjs`, driven by playwright-core), each view's
//! canvas matches `airlight render` of the same view within a tolerance (see test.mjs).
//!
//! Needs the wasm32-unknown-unknown target, wasm-bindgen-cli 0.2.130, node with `npm ci` run in
//! `web/`, and Chromium (`/usr/bin/chromium`, or `CHROMIUM=...`). Without them the test skips
//! with the reason, or fails where `AIRLIGHT_REQUIRE_WEB=1` (as `.ci/run` sets it).

use std::path::Path;
use std::process::Command;

fn missing() -> Option<String> {
    let web = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../web");
    let runs = |cmd: &str, arg: &str| Command::new(cmd).arg(arg).output().is_ok_and(|o| o.status.success());
    let targets = Command::new("rustup").args(["target", "list", "--installed"]).output();
    if !targets.is_ok_and(|o| String::from_utf8_lossy(&o.stdout).contains("wasm32-unknown-unknown")) {
        return Some("the wasm32-unknown-unknown target (rustup target add wasm32-unknown-unknown)".into());
    }
    let bindgen = Command::new("wasm-bindgen").arg("--version").output();
    if !bindgen.is_ok_and(|o| String::from_utf8_lossy(&o.stdout).contains("0.2.130")) {
        return Some("wasm-bindgen 0.2.130 (cargo install wasm-bindgen-cli --version 0.2.130)".into());
    }
    if !runs("node", "--version") {
        return Some("node".into());
    }
    if !web.join("node_modules/playwright-core").is_dir() {
        return Some("playwright-core (npm ci in web/)".into());
    }
    let chromium = std::env::var("CHROMIUM").unwrap_or_else(|_| "/usr/bin/chromium".into());
    if !Path::new(&chromium).exists() {
        return Some(format!("Chromium at {chromium} (apt-get install chromium)"));
    }
    None
}

#[test]
fn web_page_in_headless_chromium_matches_the_native_render() {
    if let Some(what) = missing() {
        assert!(
            std::env::var("AIRLIGHT_REQUIRE_WEB").as_deref() != Ok("1"),
            "AIRLIGHT_REQUIRE_WEB=1 but {what} is missing"
        );
        eprintln!("skipping the web test: it needs {what}");
        return;
    }
    let web = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../web");
    // The dev profile (web/build.sh): a cold CI run builds the page once, reusing the test
    // build's host units.
    let build =
        Command::new("bash").arg(web.join("build.sh")).env("AIRLIGHT_WEB_PROFILE", "dev").status().expect("bash runs");
    assert!(build.success(), "web/build.sh failed");
    let test = Command::new("node")
        .arg(web.join("test.mjs"))
        .arg(env!("CARGO_BIN_EXE_airlight"))
        .env("XDG_RUNTIME_DIR", std::env::temp_dir())
        .status()
        .expect("node runs");
    assert!(test.success(), "web/test.mjs failed (its output is above; images in web/out/)");
}
