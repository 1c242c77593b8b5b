// The library bundle's entry: `<mft-planner>` and `mount()` for host pages.
import { dropThreeGlobal } from "./guard";
import { MftPlanner, define, type PlannerOptions } from "./element";

dropThreeGlobal();

export { MftPlanner, define };
export type { PlannerOptions, PlanRequest, MeshInfo } from "./element";
export type { PathJson, Krl, MeshView } from "./protocol";

/**
 * Puts a planner into `element` and returns it. The returned element has
 * `loadMesh(bytes, name)`, `plan(params)` (resolves to the path JSON text),
 * `exportKrl()` (resolves to `{ src, dat, name }`) and fires `mft-mesh-loaded`,
 * `mft-plan-done` and `mft-error` events (bubbling, composed).
 */
export function mount(element: HTMLElement, options: PlannerOptions = {}): MftPlanner {
  define();
  const p = document.createElement("mft-planner") as MftPlanner;
  if (options.sample) p.setAttribute("sample", options.sample);
  if (options.persist) p.setAttribute("persist", "");
  if (options.render) p.setAttribute("render", options.render);
  element.append(p);
  return p;
}
