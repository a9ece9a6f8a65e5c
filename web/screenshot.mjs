// A screenshot of the web page (panel and canvas) after its first frame, in headless Chromium
// with WebGPU on SwiftShader, for the README:
//
//   node web/screenshot.mjs "scene=sunset&scale=2" docs/images/web-sunset.png
//   node web/screenshot.mjs "scene=sunset&scale=2" docs/images/web-webgl2-sunset.png webgl2
//
// (after web/build.sh and `npm ci` in web/).

import { serve, launch, firstFrame } from "./harness.mjs";

const [query = "", out = "web-page.png", backend = "webgpu"] = process.argv.slice(2);
const server = await serve();
// `webgl2` as the third argument: a browser without WebGPU, where the page draws on WebGL2.
const browser = await launch(backend !== "webgl2");
try {
  const page = await browser.newPage({ viewport: { width: 1000, height: 860 } });
  await page.goto(`${server.base}?${query}`);
  await firstFrame(page, 600_000);
  await page.screenshot({ path: out });
  console.log(`wrote ${out}`);
} finally {
  await browser.close();
  server.close();
}
