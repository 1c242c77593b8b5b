// The library bundle's first load (www/scripts/first-load.mjs, read from the
// built files) stays within 700,000 bytes gzipped, and a host page fetches
// exactly those files while it mounts and plans; the page-side view comes later, only when asked for.
import { test, before, after } from "node:test";
import assert from "node:assert/strict";
import { firstLoad } from "../../www/scripts/first-load.mjs";
import { launch, serve } from "./harness.mjs";

/** Bytes, gzipped (zlib level 6), of everything a host page fetches to mount the planner. */
const LIMIT = 700_000;

let browser, server, load;

before(async () => {
  load = firstLoad();
  server = await serve();
  browser = await launch();
});

after(async () => {
  await browser?.close();
  await server?.close();
});

/** Opens the host example, loads and plans the sample through its buttons;
 *  resolves to the paths (relative to www/dist) it fetched and where the view
 *  draws. `noOffscreen`: a browser without OffscreenCanvas, where the view falls back to the page. */
async function hostRequests(noOffscreen = false) {
  const context = await browser.newContext();
  const paths = [];
  context.on("request", (r) => paths.push(new URL(r.url()).pathname.slice(1)));
  const page = await context.newPage();
  if (noOffscreen) await page.addInitScript(() => delete globalThis.OffscreenCanvas);
  await page.goto(server.url + "host/");
  const logged = (re) =>
    page.waitForFunction((s) => new RegExp(s).test(document.getElementById("log").textContent), re);
  await page.waitForFunction(() => window.planner?.shadowRoot?.querySelector("canvas"));
  await page.click("#load");
  await logged("mesh loaded");
  await page.click("#plan");
  await logged("plan done|plan failed: .*not available");
  const { thread } = await page.evaluate(() => window.planner.viewer.info());
  await context.close();
  return { paths: paths.sort(), thread };
}

test("the library's first load is at most 700,000 bytes gzipped", () => {
  const list = load.files.map((f) => `${f.file} ${f.gzip}`).join(", ");
  assert.ok(load.gzip <= LIMIT, `first load ${load.gzip} bytes gzipped (${list}); the bound is ${LIMIT}`);
  assert.equal(load.files.filter((f) => f.file.endsWith(".wasm")).length, 1, `the wasm is a file of its own: ${list}`);
  assert.ok(load.lazy.length > 0, "the page-side view is a lazy chunk");
  assert.deepEqual(load.unreached, [], "every built file is either in the first load or lazy");
});

test("a host page fetches exactly the first load's files, and no lazy chunk, to mount and plan", async () => {
  const { paths, thread } = await hostRequests();
  assert.equal(thread, "worker");
  assert.deepEqual(paths, ["host/", ...load.files.map((f) => "lib/" + f.file), "samples/winglet_holes.stl"]);
});

test("without OffscreenCanvas the page fetches the lazy view instead of the render worker", async () => {
  const { paths, thread } = await hostRequests(true);
  assert.equal(thread, "page");
  const lib = paths.filter((p) => p.startsWith("lib/")).map((p) => p.slice(4));
  const renderWorker = load.files.filter((f) => !lib.includes(f.file)).map((f) => f.file);
  assert.equal(renderWorker.length, 1, `one first-load file unfetched (the render worker): ${renderWorker}`);
  assert.match(renderWorker[0], /render-worker/);
  for (const f of load.lazy) assert.ok(lib.includes(f.file), `${f.file} fetched`);
});
