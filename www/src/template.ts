// The shadow root's markup: the header, the view with its pick modes, and
// the side panel's sections (Part, Plan, Show, Result, Export); the helpers
// that write markup and numbers into it, and what every panel has (Panel).
import { CSS } from "./styles";
import { FIELDS, type Field } from "./params";

/** A template literal joined as it is (tagged only to mark markup). */
export const html = (s: TemplateStringsArray, ...v: unknown[]) =>
  s.reduce((a, b, i) => a + b + (i < v.length ? String(v[i]) : ""), "");

/** Text made safe to put in markup or an attribute. */
export function esc(s: string): string {
  return s.replace(/[&<>"]/g, (c) => ({ "&": "&amp;", "<": "&lt;", ">": "&gt;", '"': "&quot;" })[c] ?? c);
}

/** A number as the page shows it (en-GB, `digits` decimals). */
export function fmt(v: number, digits = 1): string {
  return v.toLocaleString("en-GB", { maximumFractionDigits: digits, minimumFractionDigits: digits });
}

/** The element that `sel` matches in `root`; throws when the markup lacks it. */
export function find<T extends Element = HTMLElement>(root: ParentNode, sel: string): T {
  const el = root.querySelector<T>(sel);
  if (!el) throw new Error(`mft-planner: missing ${sel}`);
  return el;
}

/** A panel of the shadow root: it finds its controls in `root` and asks `host` (the element) for the rest. */
export class Panel<Host> {
  constructor(
    protected readonly root: ShadowRoot,
    protected readonly host: Host,
  ) {}

  protected $<T extends Element = HTMLElement>(sel: string): T {
    return find<T>(this.root, sel);
  }
}

const NORMALS_HELP =
  "The tool axis at each point: the facet's vertex normals interpolated (continuous along a pass), or the facet's own normal, which jumps at every facet edge.";

/** The whole shadow root, before any part is loaded. */
export function template(): string {
  const row = (f: Field) =>
    html`<div class="row" data-kinds="${f.kinds.join(" ")}">
        <label for="f-${f.key}" title="${esc(f.help)}">${esc(f.label)}</label>
        <span class="field"><input id="f-${f.key}" name="${f.key}" inputmode="decimal" autocomplete="off"
          aria-describedby="unit-${f.key}" title="${esc(f.help)}"><span class="unit" id="unit-${f.key}">${f.unit}</span></span></div>`;
  const fields = FIELDS.filter((f) => f.group === "plan")
    .map(row)
    .join("");
  const motion = FIELDS.filter((f) => f.group === "motion")
    .map(row)
    .join("");
  return html`<style>${CSS}</style>
<div class="app">
  <header>
    <h1>MFT planner</h1>
    <label class="button" title="Open an STL, PLY or OBJ file">Open mesh…
      <input type="file" class="open" accept=".stl,.ply,.obj,model/stl,application/sla" aria-label="Open mesh file"></label>
    <span class="file" aria-live="polite"></span>
    <span class="spacer"></span>
    <span class="stage-top hint" role="status" aria-live="polite"></span>
  </header>
  <main class="view" aria-label="3D view: drag to rotate, right-drag to pan, wheel to zoom; click an edge or the surface">
    <div class="labels"></div>
    <div class="empty">Drop an STL, PLY or OBJ file here, or use “Open mesh…”.</div>
    <div class="modes" role="toolbar" aria-label="Click picks">
      <button data-mode="edge" aria-pressed="true" title="Click an edge to make it the reference">Pick edge</button>
      <button data-mode="centre" aria-pressed="false" title="Click the surface to place the spiral centre">Place centre</button>
      <button data-mode="read" aria-pressed="false" title="Click the surface to read a point">Read point</button>
    </div>
    <div class="readout" aria-live="polite"></div>
    <div class="drop">Drop the mesh to open it</div>
    <div class="message" role="alert" hidden><span class="text"></span><button class="close" aria-label="Dismiss">✕</button></div>
  </main>
  <aside class="panel">
    <section class="part-info"><h2>Part</h2><dl class="part-stats"></dl>
      <div class="row"><label for="units">File units</label><select id="units">
        <option value="auto" title="Metres for a part under 10 units across, else millimetres">automatic</option>
        <option value="mm">millimetres</option><option value="m">metres</option><option value="in">inches</option></select></div>
      <div class="units-notice" role="status" hidden><span class="text"></span>
        <button class="units-mm" title="Read the file again in millimetres">Read in millimetres</button></div>
      <div class="hint" style="margin-top:6px">Edges (click one, or click it in the view):</div>
      <div class="edges" role="group" aria-label="Reference edge"></div>
    </section>
    <section><h2>Plan</h2>
      <div class="row"><label for="kind">Path kind</label>
        <select id="kind"><option value="raster">Raster</option><option value="curve">Curve</option>
        <option value="point">Point (two distances)</option><option value="spiral">Spiral</option></select></div>
      <div class="row" data-kinds="raster curve point"><label for="edge">Reference edge</label><select id="edge"></select></div>
      <div class="row" data-kinds="point"><label for="edgeB">Edge B</label><select id="edgeB"></select></div>
      <div class="row" data-kinds="spiral"><label for="centreOf">Spiral centre</label><select id="centreOf"></select></div>
      <div class="row" data-kinds="spiral"><label for="cx">Centre x, y, z</label>
        <span class="field"><input id="cx" aria-label="Centre x"><input id="cy" aria-label="Centre y"><input id="cz" aria-label="Centre z"></span></div>
      ${fields}
      <div class="row"><label for="normals" title="${esc(NORMALS_HELP)}">Tool axis</label>
        <select id="normals" title="${esc(NORMALS_HELP)}"><option value="smooth">Smooth (vertex normals)</option>
        <option value="facet">Facet normals (paper)</option></select></div>
      <h2 style="margin-top:10px">Motion and robot</h2>
      ${motion}
      <ul class="errors" aria-live="polite"></ul>
      <div class="actions"><button class="primary plan">Plan</button><button class="cancel" disabled>Cancel</button></div>
      <progress hidden max="1"></progress><div class="stage" aria-live="polite"></div>
    </section>
    <section class="toggles"><h2>Show</h2>
      <label><input type="checkbox" class="show-normals"> Normals</label>
      <label><input type="checkbox" class="show-frames"> Tool frames (T red, V green, N blue)</label>
    </section>
    <section><h2>Result</h2><dl class="result"><dt>No plan yet</dt><dd></dd></dl>
      <ul class="warnings" aria-label="Warnings"></ul></section>
    <section><h2>Export</h2><div class="actions">
      <button class="export-krl" disabled>KRL .src/.dat</button><button class="export-json" disabled>Path JSON</button>
      <button class="export-csv" disabled>CSV</button></div></section>
  </aside>
</div>`;
}
