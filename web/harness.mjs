// What the page's scripts share: a static server for web/ on a free local port, and headless
// Chromium with WebGPU on SwiftShader (the flags of ../shared/reference/toolchain.md: WebGPU
// shows in screenshots only with exactly these) or without WebGPU.

import { chromium } from "playwright-core";
import { createServer } from "node:http";
import { readFile } from "node:fs/promises";
import { join, extname, dirname } from "node:path";
import { fileURLToPath } from "node:url";

export const web = dirname(fileURLToPath(import.meta.url));

const types = { ".html": "text/html", ".js": "text/javascript", ".wasm": "application/wasm", ".png": "image/png" };

/// Serves web/; resolves to { base: "http://127.0.0.1:PORT/", close }.
export async function serve() {
  const server = createServer(async (req, res) => {
    let path = decodeURIComponent(new URL(req.url, "http://x").pathname);
    if (path.endsWith("/")) path += "index.html";
    try {
      const body = await readFile(join(web, path));
      res.writeHead(200, { "content-type": types[extname(path)] || "application/octet-stream" });
      res.end(body);
    } catch {
      res.writeHead(404);
      res.end();
    }
  });
  await new Promise((ok) => server.listen(0, "127.0.0.1", ok));
  return { base: `http://127.0.0.1:${server.address().port}/`, close: () => server.close() };
}

/// Headless Chromium with WebGPU (on SwiftShader), or with `webgpu` false a browser without it
/// (no adapter: the page falls back to WebGL2, which headless Chromium draws on SwiftShader).
export function launch(webgpu = true) {
  return chromium.launch({
    executablePath: process.env.CHROMIUM || "/usr/bin/chromium",
    args: webgpu
      ? ["--enable-unsafe-webgpu", "--enable-features=Vulkan", "--use-vulkan=swiftshader", "--use-angle=swiftshader"]
      : ["--use-angle=swiftshader"],
  });
}

/// Waits for the page's first frame (or its error, thrown).
export async function firstFrame(page, timeout) {
  await page.waitForFunction(() => window.airlight && (window.airlight.frames > 0 || window.airlight.error), null, {
    timeout,
  });
  const error = await page.evaluate(() => window.airlight.error);
  if (error) throw new Error(`the page reports: ${error}`);
}
