// Reach on the page (issue 14, item 4): a plan whose robot program has a
// pose out of reach colours the unreachable points red on the path, and the
// message names the page's own fields (Spin, Singularity margin), not CLI
// flags; with the Spin field set to Free the same plan is reached.
import { test, before, after } from "node:test";
import assert from "node:assert/strict";
import { join } from "node:path";
import { launch, serve, openPage, shadowText, waitStatus, canvasPixels, pageXY, results } from "./harness.mjs";

let browser, server, page, errors;

before(async () => {
  server = await serve();
  browser = await launch();
  const context = await browser.newContext({ viewport: { width: 1280, height: 800 } });
  ({ page, errors } = await openPage(context, server.url));
  await waitStatus(page, /Loaded winglet_holes\.stl|Restored/);
});

after(async () => {
  await browser?.close();
  await server?.close();
});

/** Waits until the robot program of the current plan is worked out (or has failed) and returns its reach. */
async function reachOfPlan() {
  await page.waitForFunction(
    () => {
      const el = document.querySelector("mft-planner");
      return el.reach !== null;
    },
    null,
    { timeout: 240000, polling: 250 },
  );
  return page.evaluate(() => {
    const r = document.querySelector("mft-planner").reach;
    return { points: Array.from(r.points), summary: r.summary, failure: r.failure ?? null };
  });
}

test(
  "unreachable points are red on the path and the message names the page's fields",
  { timeout: 600000 },
  async () => {
    // The winglet raster from edge #4 with the spin held (fixed, 0°): a pose
    // meets the wrist singularity (tests/robot_winglet.rs).
    await page.evaluate(() =>
      document.querySelector("mft-planner").plan({ kind: "raster", edge: 4, step: 29.4, spin: "fixed", spin_angle: 0 }),
    );
    await waitStatus(page, /Planned raster/);
    const reach = await reachOfPlan();
    assert.ok(reach.failure, "the program fails: a pose out of reach");
    assert.equal(reach.failure.remedy, "lower_margin_or_tilt_part");
    const unreachable = reach.points.filter((c) => c === 3).length;
    assert.ok(unreachable > 0, "some path points are unreachable");
    // The message, in the Result's warnings, names the page's fields.
    const warnings = await shadowText(page, ".warnings");
    assert.match(warnings, /cannot be reached: A5 = [0-9.]+° within the singularity margin/);
    assert.match(warnings, /set Spin to Free, or lower Singularity margin \(now 5°\)/);
    assert.doesNotMatch(warnings, /--/, "no CLI flag in the page's message");
    // The view marks exactly the unreachable points, in red.
    const info = await page.evaluate(() => document.querySelector("mft-planner").viewer.info());
    assert.equal(info.reachMarks[2], unreachable, "one red mark an unreachable point");
    const path = await page.evaluate(async () => JSON.parse(await document.querySelector("mft-planner").pathJson()));
    const points = path.passes.flatMap((p) => p.segments.flatMap((s) => s.points));
    assert.equal(points.length, reach.points.length);
    const red = points.filter((_, i) => reach.points[i] === 3);
    const at = [];
    for (const p of red.filter((_, i) => i % Math.max(1, Math.floor(red.length / 20)) === 0).slice(0, 20))
      at.push(await pageXY(page, p));
    await page.waitForTimeout(300);
    const px = await canvasPixels(
      page,
      at.map((q) => ({ x: q.cx, y: q.cy })),
    );
    const reddish = px.filter(([r, g, b]) => r > 180 && g < 90 && b < 90).length;
    assert.ok(
      reddish >= at.length * 0.6,
      `${reddish} of ${at.length} unreachable points drawn red: ${JSON.stringify(px.slice(0, 3))}`,
    );
    await page.screenshot({ path: join(results, "reach-01-unreachable.png") });
    // The Spin field set to Free: the same plan is reached, no red mark is left.
    await page.evaluate(() => {
      const sel = document.querySelector("mft-planner").shadowRoot.querySelector("#spin");
      sel.value = "free";
      sel.dispatchEvent(new Event("change"));
    });
    await page.waitForFunction(
      () => {
        const r = document.querySelector("mft-planner").reach;
        return r !== null && !r.failure;
      },
      null,
      { timeout: 300000, polling: 500 },
    );
    const after = await reachOfPlan();
    assert.equal(after.summary.unreachable, 0);
    const info2 = await page.evaluate(() => document.querySelector("mft-planner").viewer.info());
    assert.equal(info2.reachMarks[2], 0, "no red mark");
    assert.equal(info2.reachMarks[0] + info2.reachMarks[1], after.points.filter((c) => c === 1 || c === 2).length);
    assert.doesNotMatch(await shadowText(page, ".warnings"), /cannot be reached/);
    await page.screenshot({ path: join(results, "reach-02-free-spin.png") });
    assert.deepEqual(errors, []);
  },
);
