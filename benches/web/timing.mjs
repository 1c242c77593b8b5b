// Benchmark (not a test): the winglet raster (edge #1, step 29.4 mm) timed
// in the page's worker (raster and path JSON), median of several plans,
// beside the native median of the same work from `cargo bench --bench plan`;
// written to test-results/web-timing.json.
// Run: npm run build && npm run bench:web
import { test, before, after } from "node:test";
import { execFileSync } from "node:child_process";
import { writeFile } from "node:fs/promises";
import { join } from "node:path";
import { launch, serve, openPage, waitStatus, results, repo } from "../../tests/e2e/harness.mjs";

/** The native medians (ms) from the planner benchmark: the raster alone,
 *  and the raster with its path JSON (what the worker's plan does, and `mft raster`). */
function nativeMs() {
  const out = execFileSync("cargo", ["bench", "--bench", "plan"], { cwd: repo, encoding: "utf8" });
  const median = (re) => {
    const line = out.split("\n").find((l) => re.test(l));
    const m = line && line.match(/median\s+([0-9.]+)/);
    return m ? Number(m[1]) : null;
  };
  return { raster: median(/^raster winglet edge #1,/), withJson: median(/^raster winglet edge #1 \+ path JSON/) };
}

let browser, server, page;

before(async () => {
  server = await serve();
  browser = await launch();
  const context = await browser.newContext({ viewport: { width: 1280, height: 800 } });
  ({ page } = await openPage(context, server.url));
  await waitStatus(page, /Loaded winglet_holes\.stl/);
});

after(async () => {
  await browser?.close();
  await server?.close();
});

test("winglet raster in Chromium against the native time", { timeout: 300000 }, async () => {
  const runs = 9;
  const ms = await page.evaluate(async (n) => {
    const client = document.querySelector("mft-planner").client;
    const out = [];
    for (let i = 0; i < n + 1; i++) out.push((await client.plan("raster", { edge: 1, step: 29.4 })).ms);
    return out.slice(1); // the first run warms up
  }, runs);
  ms.sort((a, b) => a - b);
  const median = ms[Math.floor(ms.length / 2)];
  const native = nativeMs();
  const report = {
    what: "raster winglet edge #1, step 29.4 mm, with its path JSON",
    runs,
    medianMs: median,
    allMs: ms,
    nativeMs: native.withJson,
    nativeRasterOnlyMs: native.raster,
    ratio: native.withJson ? median / native.withJson : null,
  };
  await writeFile(join(results, "web-timing.json"), JSON.stringify(report, null, 2));
  console.log("winglet raster in Chromium:", JSON.stringify(report));
});
