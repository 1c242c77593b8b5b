// A scan in metres opened in the page: the automatic File units read it in
// metres, a notice beside the part says so, and one click reads it again in
// millimetres. The scan is ../shared/meshes/real/raw_mesh.ply; without it the
// test fails (it never passes without its data).
import { test, before, after } from "node:test";
import assert from "node:assert/strict";
import { access } from "node:fs/promises";
import { join } from "node:path";
import { launch, serve, openPage, shadowText, waitStatus, repo } from "./harness.mjs";

const scan = join(repo, "../shared/meshes/real/raw_mesh.ply");
let browser, server, page, errors;

before(async () => {
  await access(scan); // a missing scan fails the test, it does not skip it
  server = await serve();
  browser = await launch();
  const context = await browser.newContext({ viewport: { width: 1280, height: 800 } });
  ({ page, errors } = await openPage(context, server.url));
  await waitStatus(page, /Loaded winglet_holes\.stl/);
});

after(async () => {
  await browser?.close();
  await server?.close();
});

const planner = () => page.locator("mft-planner");
const size = async () => (await shadowText(page, ".part-stats")).match(/Size(.*?) mm/)?.[1];
const noticeShown = () => planner().locator(".units-notice").isVisible();

test("a scan in metres opens in metres with a notice, and one click reads it in millimetres", async () => {
  // The bundled winglet (millimetres) shows no notice.
  assert.equal(await noticeShown(), false);
  assert.equal(await planner().locator("#units").inputValue(), "auto");
  await planner().locator("input.open").setInputFiles(scan);
  await waitStatus(page, /Loaded raw_mesh\.ply/);
  assert.equal(await size(), "1,277 × 562 × 206");
  assert.match(await shadowText(page, ".part-stats"), /Area0\.504 m²/);
  assert.equal(await noticeShown(), true, "the notice is visible beside the part");
  assert.match(await shadowText(page, ".units-notice .text"), /^read in metres: the part is only 1\.277 units across/);
  await planner().locator(".units-mm").click();
  await page.waitForFunction(() =>
    /Size1 × 1 × 0 mm/.test(document.querySelector("mft-planner").shadowRoot.querySelector(".part-stats").textContent),
  );
  assert.equal(await noticeShown(), false, "read in millimetres: no notice");
  assert.equal(await planner().locator("#units").inputValue(), "mm");
  // Explicit metres: the same part, no notice.
  await planner().locator("#units").selectOption("m");
  await page.waitForFunction(() =>
    /Size1,277 × 562 × 206 mm/.test(
      document.querySelector("mft-planner").shadowRoot.querySelector(".part-stats").textContent,
    ),
  );
  assert.equal(await noticeShown(), false, "an explicit unit is not announced");
  assert.deepEqual(errors, []);
});

test("a raster from a short edge of the scan shows its coverage and warns, naming the longest edge", async () => {
  await planner().locator("#units").selectOption("auto");
  await page.waitForFunction(() =>
    /Size1,277 × 562 × 206 mm/.test(
      document.querySelector("mft-planner").shadowRoot.querySelector(".part-stats").textContent,
    ),
  );
  await page.evaluate(() => document.querySelector("mft-planner").plan({ kind: "raster", edge: 1, step: 29.4 }));
  await page.waitForFunction(
    () => document.querySelector("mft-planner").shadowRoot.querySelector(".result .coverage") !== null,
    null,
    { timeout: 60000 },
  );
  const share = Number((await shadowText(page, ".result .coverage")).replace(" %", ""));
  assert.ok(share > 50 && share < 99, `coverage ${share} %`);
  const longest = await page.evaluate(() => {
    const edges = document.querySelector("mft-planner").mesh.edges;
    return edges.reduce((a, b) => (b.length > a.length ? b : a)).id;
  });
  const warnings = await shadowText(page, ".warnings");
  assert.match(
    warnings,
    new RegExp(`of the part has no pass within half a step; the longest edge, #${longest}, covers`),
  );
  assert.deepEqual(errors, []);
});
