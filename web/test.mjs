// The web page's test: serve web/ on a local port, open the page in headless Chromium (WebGPU on
// SwiftShader, flags from ../shared/reference/toolchain.md; or, for the WebGL2 views, a browser
// without WebGPU, where the page falls back to WebGL2) for each view below, wait for its
// first frame, screenshot the canvas, render the same view natively (`airlight render` of the
// scene text the page reports, on whatever adapter this machine has), and compare the two PNGs
// pixel by pixel in the page; then, where a view says `move`, orbit its camera and check that the
// next frame built nothing (pipelines, tables, shadow faces, counted by the GPU crate), and on
// WebGL2's sunset that a dragged sun builds nothing either. Fails when a view does not render,
// differs beyond tolerance, or a camera move or the sun's drag builds anything.
//
//   node web/test.mjs [path/to/airlight]      (after web/build.sh; `npm ci` in web/ first)
//
// Writes web/out/: web-NAME.png (the canvas), native-NAME.png, NAME.toml, report.json.

import { serve, launch, firstFrame, web } from "./harness.mjs";
import { writeFile, mkdir } from "node:fs/promises";
import { execFileSync } from "node:child_process";
import { join } from "node:path";

const out = join(web, "out");
const airlight = process.argv[2] || join(web, "..", "target", "debug", "airlight");
// Small views and light settings keep SwiftShader (a CPU emulating the GPU, about 200x slower
// than lavapipe on these compute passes) inside CI's time: a sky, and light beams through a
// perforated shade. `knobs` are given to both the page and `airlight render`.
const views = [
  { name: "sky-noon", query: "scene=sky-noon&scale=0.25", knobs: {} },
  { name: "lamp", query: "scene=lamp&scale=0.15", knobs: { quality: "interactive" }, move: true },
  // From space on WebGPU: the sampling spheres at nodes, the rest listed for an indirect dispatch.
  { name: "earth-from-space", query: "scene=earth-from-space&scale=0.2", knobs: {} },
  // A browser without WebGPU: the page falls back to WebGL2 by itself and draws the skies with
  // fragment shaders (airlight_gpu::sky::fragment), compared with the same native render.
  { name: "webgl2-sunset", query: "scene=sunset&scale=0.25", knobs: {}, webgl2: true, move: true },
  { name: "webgl2-earth-from-space", query: "scene=earth-from-space&scale=0.2", knobs: {}, webgl2: true },
  // The light beams by raymarch (airlight_gpu::beams::fragment), against the native raymarch
  // with the same rasterised camera pass (`native`: arguments for `airlight render` alone).
  {
    name: "webgl2-lamp", query: "scene=lamp&scale=0.5", knobs: { steps: 64 }, method: "raymarch",
    native: ["--camera-rays", "raster"], webgl2: true, move: true,
  },
];
// Per channel, 8-bit sRGB after the same tone map: mean and 99th-percentile absolute difference.
const tolerance = { mean: 2.0, p99: 8.0 };

const server = await serve();
const base = server.base;
await mkdir(out, { recursive: true });
const webgpu = await launch();
const webgl2 = await launch(false);
const report = [];
let failed = false;
try {
  for (const view of views) {
    const browser = view.webgl2 ? webgl2 : webgpu;
    const page = await browser.newPage({ viewport: { width: 1280, height: 800 } });
    page.on("console", (m) => console.log(`  [page] ${m.text()}`));
    const knobs = Object.entries(view.knobs);
    // Refinement off: the picture compared is the chosen preset's (refinement is checked below).
    await page.goto(`${base}?${view.query}${knobs.map(([k, v]) => `&${k}=${v}`).join("")}&refine=off`);
    await firstFrame(page, 300_000);
    const state = await page.evaluate(() => ({ ms: window.airlight.ms }));
    const adapter = await page.evaluate(() => document.getElementById("stats").textContent.split("\n")[0]);
    // The page says which back end draws, and it is the one this browser allows.
    const backend = await page.evaluate(() => window.airlight.backend);
    const expected = view.webgl2 ? "WebGL2" : "WebGPU";
    if (!backend.startsWith(expected)) {
      console.log(`${view.name}: drawn with ${backend}, expected ${expected}: FAILED`);
      failed = true;
    }
    const shot = await page.locator("#canvas").screenshot();
    await writeFile(join(out, `web-${view.name}.png`), shot);
    // The page names assets under scenes/; the native render reads them from the repository.
    const scenes = join(web, "..", "scenes");
    const text = (await page.evaluate(() => document.getElementById("text").value)).replaceAll('"scenes/', `"${scenes}/`);
    const toml = join(out, `${view.name}.toml`);
    await writeFile(toml, text);
    const native = join(out, `native-${view.name}.png`);
    const args = knobs.flatMap(([k, v]) => [`--${k}`, String(v)]);
    execFileSync(airlight, ["render", toml, "--method", view.method || "dobashi2002", ...args, ...(view.native || []), "-o", native], { stdio: "inherit" });
    const stats = await page.evaluate(
      async ([a, b]) => {
        const pixels = async (url) => {
          const img = new Image();
          img.src = url;
          await img.decode();
          const c = new OffscreenCanvas(img.width, img.height);
          const g = c.getContext("2d");
          g.drawImage(img, 0, 0);
          return { w: img.width, h: img.height, data: g.getImageData(0, 0, img.width, img.height).data };
        };
        const [p, q] = [await pixels(a), await pixels(b)];
        if (p.w !== q.w || p.h !== q.h) return { size: [p.w, p.h, q.w, q.h] };
        const d = [];
        for (let i = 0; i < p.data.length; i += 4)
          for (let c = 0; c < 3; c++) d.push(Math.abs(p.data[i + c] - q.data[i + c]));
        d.sort((x, y) => x - y);
        const mean = d.reduce((s, x) => s + x, 0) / d.length;
        const brightest = Math.max(...q.data.filter((_, i) => i % 4 !== 3));
        // How many channel values differ by more than 8 (isolated pixels on edges, where the
        // rasterisers of two back ends may cover a pixel differently).
        const beyond8 = d.filter((x) => x > 8).length;
        return { width: p.w, height: p.h, mean, p99: d[Math.floor(0.99 * (d.length - 1))], max: d[d.length - 1], beyond8, brightest };
      },
      [`data:image/png;base64,${shot.toString("base64")}`, `${base}out/native-${view.name}.png`],
    );
    const ok = !stats.size && stats.mean <= tolerance.mean && stats.p99 <= tolerance.p99 && stats.brightest > 16;
    report.push({ view: view.name, adapter, backend, frame_ms: state.ms, ...stats, ok });
    console.log(`${view.name}: ${JSON.stringify(stats)} on ${adapter}, ${backend}, ${state.ms.toFixed(0)} ms per frame: ${ok ? "ok" : "FAILED"}`);
    failed ||= !ok;
    if (view.move) {
      // A camera move draws one frame and builds nothing: no pipeline, table or shadow face
      // (on WebGL2 too).
      const before = await page.evaluate(() => ({ builds: Array.from(window.airlight.app.builds()), frames: window.airlight.frames }));
      await page.evaluate(() => { window.airlight.app.orbit(0.05, 0.02); window.airlight.redraw(); });
      await page.waitForFunction((n) => window.airlight.frames > n || window.airlight.error, before.frames, { timeout: 300_000 });
      const after = await page.evaluate(() => ({
        builds: Array.from(window.airlight.app.builds()), moves: window.airlight.app.moves(), ms: window.airlight.ms, error: window.airlight.error,
      }));
      const still = !after.error && after.moves === 1 && JSON.stringify(after.builds) === JSON.stringify(before.builds);
      console.log(`${view.name}, camera moved: ${after.ms.toFixed(0)} ms, builds ${JSON.stringify(before.builds)} -> ${JSON.stringify(after.builds)} (pipelines, tables, shadow faces), ${after.moves} moves: ${still ? "ok" : "FAILED"}`);
      report.push({ view: `${view.name} moved`, frame_ms: after.ms, builds_before: before.builds, builds_after: after.builds, ok: still });
      failed ||= !still;
      if (view.name === "webgl2-sunset") {
        // The sun dragged: the sky's fragment passes draw their table again and build nothing
        // (issue 29: a moved sun rebuilds only what depends on it, on WebGL2 too).
        const still = await page.evaluate(() => ({ builds: Array.from(window.airlight.app.builds()), frames: window.airlight.frames, updates: window.airlight.app.updates() }));
        await page.evaluate(() => { window.airlight.app.drag_light(0.03, 0.02); window.airlight.redraw(); });
        await page.waitForFunction((n) => window.airlight.frames > n || window.airlight.error, still.frames, { timeout: 300_000 });
        const sunMoved = await page.evaluate(() => ({ builds: Array.from(window.airlight.app.builds()), updates: window.airlight.app.updates(), ms: window.airlight.ms, error: window.airlight.error, frames: window.airlight.frames, settle: window.airlight.app.settle() }));
        // Still again, the page draws once more by itself, the full table (app.settle turns false).
        // (settle() turns false as that frame is encoded: wait for the frame itself.)
        await page.waitForFunction((n) => window.airlight.error || (window.airlight.frames > n && !window.airlight.app.settle()), sunMoved.frames, { timeout: 300_000 });
        const settled = await page.evaluate(() => ({ settle: window.airlight.app.settle(), frames: window.airlight.frames, builds: Array.from(window.airlight.app.builds()) }));
        const cheap = !sunMoved.error && sunMoved.updates === still.updates + 1 && JSON.stringify(sunMoved.builds) === JSON.stringify(still.builds)
          && sunMoved.settle && !settled.settle && settled.frames > still.frames + 1 && JSON.stringify(settled.builds) === JSON.stringify(still.builds);
        console.log(`${view.name}, sun dragged: ${sunMoved.ms.toFixed(0)} ms, builds ${JSON.stringify(still.builds)} -> ${JSON.stringify(sunMoved.builds)}, updates ${still.updates} -> ${sunMoved.updates}, then still: frames ${still.frames} -> ${settled.frames}, settled ${!settled.settle}: ${cheap ? "ok" : "FAILED"}`);
        report.push({ view: `${view.name} sun dragged`, frame_ms: sunMoved.ms, builds_before: still.builds, builds_after: sunMoved.builds, ok: cheap });
        failed ||= !cheap;
        // A sky with light beams (sun shafts): WebGL2 cannot run it, and the page says so.
        await page.evaluate(() => { document.getElementById("scene").value = "sky-shafts"; document.getElementById("scene").onchange(); });
        await page.waitForFunction(() => window.airlight.error, null, { timeout: 60_000 });
        const said = await page.evaluate(() => window.airlight.error);
        const clear = /WebGL2/.test(said) && /WebGPU/.test(said);
        console.log(`${view.name}, the sky-shafts scene on WebGL2: "${said}": ${clear ? "ok" : "FAILED"}`);
        report.push({ view: `${view.name} sky-shafts`, error: said, ok: clear });
        failed ||= !clear;
      }
    }
    if (view.move && !view.webgl2) {
      // The address bar holds the moved view: opened anew, it shows the same scene (every
      // number of the scene text within 1e-9 of the moved page's). This page refines while
      // still (checked below).
      const moved = await page.evaluate(() => ({ search: location.search, text: document.getElementById("text").value }));
      const again = await browser.newPage({ viewport: { width: 1280, height: 800 } });
      await again.goto(`${base}${moved.search}&refine=high`);
      await firstFrame(again, 300_000);
      const text = await again.evaluate(() => document.getElementById("text").value);
      const numbers = (t) => (t.match(/-?\d+(\.\d+)?(e-?\d+)?/g) || []).map(Number);
      const [a, b] = [numbers(moved.text), numbers(text)];
      const same = a.length > 10 && a.length === b.length && a.every((x, i) => Math.abs(x - b[i]) <= 1e-9 * Math.max(1, Math.abs(x)));
      console.log(`${view.name}, permalink ${moved.search}: ${same ? "ok" : "FAILED"} (${a.length} numbers)`);
      report.push({ view: `${view.name} permalink`, search: moved.search, ok: same });
      failed ||= !same;
      // Still, the page refines to the high preset (pipelines, no table or shadow face); a move
      // draws the interactive preset again and the still view refines once more, building
      // nothing. Read from the page's record of each frame (what it showed, what was built).
      const shownHigh = (moves) => window.airlight.history.some((h) => h.shown === "high" && h.moves === moves);
      await again.waitForFunction(shownHigh, 0, { timeout: 300_000 });
      await again.evaluate(() => { window.airlight.app.orbit(0.05, 0.0); window.airlight.redraw(); });
      await again.waitForFunction(shownHigh, 1, { timeout: 300_000 });
      const history = await again.evaluate(() => window.airlight.history);
      const at = (shown, moves) => history.find((h) => h.shown === shown && h.moves === moves)?.builds;
      const [first, high, back, high2] = [at("interactive", 0), at("high", 0), at("interactive", 1), at("high", 1)];
      const eq = (x, y) => JSON.stringify(x) === JSON.stringify(y);
      const refined = !!(first && high && back && high2) && high[0] > first[0] && high[1] === first[1] && high[2] === first[2] && eq(back, high) && eq(high2, high);
      console.log(`${view.name}, refined while still: builds ${JSON.stringify(first)} -> ${JSON.stringify(high)}, after a move ${JSON.stringify(back)}, refined again ${JSON.stringify(high2)}: ${refined ? "ok" : "FAILED"}`);
      report.push({ view: `${view.name} refined`, builds_first: first, builds_high: high, builds_moved: back, builds_again: high2, ok: refined });
      failed ||= !refined;
      await again.close();

      // The lights' power: rewritten in place, nothing built.
      const lit = await page.evaluate(() => ({ builds: Array.from(window.airlight.app.builds()), frames: window.airlight.frames }));
      await page.evaluate(() => { window.airlight.app.set("light_scale", 1.5); window.airlight.redraw(); });
      await page.waitForFunction((n) => window.airlight.frames > n || window.airlight.error, lit.frames, { timeout: 300_000 });
      const brighter = await page.evaluate(() => ({ builds: Array.from(window.airlight.app.builds()), updates: window.airlight.app.updates() }));
      const power = brighter.updates === 1 && JSON.stringify(brighter.builds) === JSON.stringify(lit.builds);
      console.log(`${view.name}, lights x1.5: builds ${JSON.stringify(lit.builds)} -> ${JSON.stringify(brighter.builds)}, ${brighter.updates} updates: ${power ? "ok" : "FAILED"}`);
      report.push({ view: `${view.name} light power`, builds_before: lit.builds, builds_after: brighter.builds, ok: power });
      failed ||= !power;

      // The light dragged: its six shadow faces rendered again (and the table over its new
      // reach), no pipeline.
      const dragFrames = await page.evaluate(() => window.airlight.frames);
      await page.evaluate(() => { window.airlight.app.drag_light(0.03, 0.0); window.airlight.redraw(); });
      await page.waitForFunction((n) => window.airlight.frames > n || window.airlight.error, dragFrames, { timeout: 300_000 });
      const dragged = await page.evaluate(() => ({ builds: Array.from(window.airlight.app.builds()), updates: window.airlight.app.updates() }));
      const [b0, b1] = [brighter.builds, dragged.builds];
      const drag = dragged.updates === 2 && b1[0] === b0[0] && b1[1] - b0[1] <= 1 && b1[2] - b0[2] === 6;
      console.log(`${view.name}, light dragged: builds ${JSON.stringify(b0)} -> ${JSON.stringify(b1)}, ${dragged.updates} updates: ${drag ? "ok" : "FAILED"}`);
      report.push({ view: `${view.name} light dragged`, builds_before: b0, builds_after: b1, ok: drag });
      failed ||= !drag;
    }
    await page.close();
  }
} finally {
  await webgpu.close();
  await webgl2.close();
  server.close();
  await writeFile(join(out, "report.json"), JSON.stringify({ tolerance, report }, null, 2));
}
if (failed) {
  console.error(`the web page differs from the native render beyond ${JSON.stringify(tolerance)}`);
  process.exit(1);
}
