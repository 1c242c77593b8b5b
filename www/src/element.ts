// <mft-planner>: the whole planner as a custom element in a shadow root.
// The page is one full-window element; host pages embed the same element
// (library bundle) and drive it through its methods and events.
import { KernelClient, Cancelled } from "./kernel-client";
import { CSS } from "./styles";
import { FIELDS, checkField, checkRequest, defaults, kernelParams, krlRequest, type UiParams } from "./params";
import type {
  Capabilities,
  Hit,
  Krl,
  KrlSummary,
  LoadOptions,
  MeshSummary,
  PathInfo,
  PathJson,
  PathKind,
} from "./protocol";
import { SessionStore } from "./session";
import { baseName, download, toCsv } from "./exports";
import { View } from "./view";
import { bridgeUrl, BridgePanel, BRIDGE_PANEL_HTML, type ToolPose } from "./bridge-panel";

type Mode = "edge" | "centre" | "read";

/** Options of `mount()` and attributes of the element. */
export interface PlannerOptions {
  /** URL of a mesh opened when there is no saved session. */
  sample?: string;
  /** Keep the last session in IndexedDB and restore it on load. */
  persist?: boolean;
  /** "page" draws the view on the page's thread even where a worker could
   *  (attribute `render="page"`); by default it draws in a render worker
   *  when OffscreenCanvas with WebGL2 is there. */
  render?: "worker" | "page";
}

/** What `plan()` accepts: the kind, the picks and any field (step, standoff, ...). */
export type PlanRequest = Partial<{
  kind: PathKind;
  edge: number;
  edgeB: number;
  centre: [number, number, number] | { point: [number, number, number] } | { hole: number };
}> &
  Record<string, unknown>;

export interface MeshInfo {
  name: string;
  triangles: number;
  edges: { id: number; length: number }[];
  holes: number;
  repairs: string[];
  warnings: string[];
}

const html = (s: TemplateStringsArray, ...v: unknown[]) =>
  s.reduce((a, b, i) => a + b + (i < v.length ? String(v[i]) : ""), "");

function esc(s: string): string {
  return s.replace(/[&<>"]/g, (c) => ({ "&": "&amp;", "<": "&lt;", ">": "&gt;", '"': "&quot;" })[c] ?? c);
}

/** Resolves in a task of its own: big steps after a plan (the session's
 *  copy, the robot program's request) then never add up to a long task. */
function nextTask(): Promise<void> {
  return new Promise((resolve) => setTimeout(resolve, 0));
}

function fmt(v: number, digits = 1): string {
  return v.toLocaleString("en-GB", { maximumFractionDigits: digits, minimumFractionDigits: digits });
}

export class MftPlanner extends HTMLElement {
  static observedAttributes = ["sample", "persist", "display-triangles", "bridge"];

  private root: ShadowRoot;
  private client: KernelClient | null = null;
  private viewer: View | null = null;
  private store: SessionStore | null = null;
  private caps: Capabilities | null = null;
  private bridgePanel: BridgePanel | null = null;
  private mesh: MeshSummary | null = null;
  private blob: Blob | null = null;
  private name = "";
  private params: UiParams = defaults();
  private pathJson: string | null = null;
  /** What the page shows of the current path (the view parses the path, not the page). */
  private pathInfo: PathInfo | null = null;
  private parsedPath: PathJson | null = null;
  private pathShown = 0;
  private mode: Mode = "edge";
  private busy = false;
  private started = false;
  private pickPoint: [number, number, number] | null = null;
  /** Resolves once the first mesh (session or sample) is in, or failed. */
  ready: Promise<void> = Promise.resolve();

  constructor() {
    super();
    this.root = this.attachShadow({ mode: "open" });
  }

  connectedCallback(): void {
    if (this.started) return;
    this.started = true;
    this.render();
    // The view draws in its own worker unless it cannot (or `render="page"`).
    const view = new View(
      this.$(".view"),
      this.$(".labels"),
      (h) => void this.onHit(h),
      this.getAttribute("render") === "page" ? "page" : undefined,
    );
    this.viewer = view;
    // Display buffers go from the planning worker straight to the view.
    this.client = new KernelClient(
      () => new Worker(new URL("./kernel-worker.ts", import.meta.url), { type: "module" }),
      (port) => view.attachPort(port),
    );
    const cap = Number(this.getAttribute("display-triangles"));
    if (cap > 0) this.client.displayTriangles = cap;
    this.bind();
    this.startBridgePanel();
    this.ready = this.boot();
  }

  disconnectedCallback(): void {
    this.bridgePanel?.dispose();
    this.bridgePanel = null;
    this.client?.dispose();
    this.viewer?.destroy();
    this.client = null;
    this.viewer = null;
    this.started = false;
  }

  private async boot(): Promise<void> {
    try {
      this.caps = await this.client!.capabilities();
      this.showCaps();
    } catch (e) {
      this.fail("start", e);
      return;
    }
    if (this.hasAttribute("persist")) {
      this.store = new SessionStore("last");
      const s = await this.store.load();
      if (s) {
        if (s.params)
          this.params = { ...defaults(), ...s.params, values: { ...defaults().values, ...s.params.values } };
        this.syncForm();
        if (s.units) this.$<HTMLSelectElement>("#units").value = s.units;
        if (await this.openBlob(s.blob, s.name, false)) {
          if (s.pathJson) {
            await this.showPath(s.pathJson, "restored");
            void this.updateRobot();
          }
          this.status(`Restored the last session: ${s.name}`);
        }
        return;
      }
    }
    const sample = this.getAttribute("sample");
    if (sample) await this.openUrl(sample);
  }

  // ---- public API -------------------------------------------------------

  /** Loads mesh bytes (STL, PLY or OBJ; the name's extension picks the format). */
  async loadMesh(bytes: ArrayBuffer | Uint8Array, name: string): Promise<MeshInfo> {
    const ok = await this.openBlob(new Blob([bytes as BlobPart]), name, true);
    if (!ok || !this.mesh) throw new Error(this.lastError ?? `${name}: could not load`);
    return this.meshInfo();
  }

  /** Plans with the current parameters overridden by `request`; resolves to the path JSON text. */
  async plan(request: PlanRequest = {}): Promise<string> {
    this.applyRequest(request);
    const json = await this.runPlan();
    if (json === null) throw new Error(this.lastError ?? "planning failed");
    return json;
  }

  /** The KRL program of the current plan: `{ src, dat, name }`. */
  async exportKrl(): Promise<Krl> {
    if (!this.pathJson) throw new Error("no plan yet: plan a path before exporting KRL");
    return this.client!.krl(this.pathJson, this.krlParams());
  }

  /** The current path JSON text (null before a plan). */
  get pathJsonText(): string | null {
    return this.pathJson;
  }

  get parameters(): UiParams {
    return structuredClone(this.params);
  }

  /** Stops a running plan (the worker is restarted). */
  cancel(): void {
    if (!this.busy) return;
    this.client!.cancel();
  }

  // ---- loading ------------------------------------------------------------

  private lastError: string | null = null;

  private async openUrl(url: string): Promise<void> {
    try {
      const r = await fetch(url);
      if (!r.ok) throw new Error(`${url}: HTTP ${r.status}`);
      await this.openBlob(await r.blob(), decodeURIComponent(url.split("/").pop() || "sample.stl"), true);
    } catch (e) {
      this.fail("load", e);
    }
  }

  private async openFile(file: File): Promise<void> {
    try {
      await this.openBlob(file, file.name, true);
    } catch (e) {
      this.fail("load", e);
    }
  }

  private async openBlob(blob: Blob, name: string, fresh: boolean): Promise<boolean> {
    this.setBusy(true, `Loading ${name}…`);
    try {
      const { mesh, displayKey, ms } = await this.client!.load(blob, name, this.loadOptions());
      // The page keeps the part without its display buffers (the view has them).
      const { positions: _p, normals: _n, indices: _i, ...summary } = mesh;
      this.mesh = summary;
      this.blob = blob;
      this.name = name;
      if (fresh) {
        this.params.edge = null;
        this.params.edgeB = null;
        this.params.centre = null;
        this.params.centreHole = null;
        this.clearPath();
      }
      this.viewer!.setMesh(mesh, displayKey);
      this.viewer!.mark(this.params.centre, "centre", 0xe91e63);
      this.showMesh();
      this.syncForm();
      this.hideMessage();
      this.status(`Loaded ${name}: ${mesh.triangles.toLocaleString("en-GB")} triangles in ${fmt(ms / 1000, 2)} s`);
      if (fresh) void this.store?.saveMesh(name, blob, this.loadOptions().units, this.params);
      this.emit("mft-mesh-loaded", this.meshInfo());
      return true;
    } catch (e) {
      this.fail("load", e);
      return false;
    } finally {
      this.setBusy(false);
    }
  }

  private loadOptions(): LoadOptions {
    return { units: this.$<HTMLSelectElement>("#units").value as LoadOptions["units"] };
  }

  private meshInfo(): MeshInfo {
    const m = this.mesh!;
    return {
      name: m.name,
      triangles: m.triangles,
      edges: m.edges.map((e) => ({ id: e.id, length: e.length })),
      holes: m.loops.filter((l) => l.kind === "hole").length,
      repairs: [...m.repairs],
      warnings: [...m.warnings],
    };
  }

  // ---- planning -----------------------------------------------------------

  private applyRequest(r: PlanRequest): void {
    for (const [k, v] of Object.entries(r)) {
      if (k === "kind") this.params.kind = v as PathKind;
      else if (k === "edge") this.params.edge = v as number;
      else if (k === "edgeB" || k === "edge_b") this.params.edgeB = v as number;
      else if (k === "centre") {
        const c = v as [number, number, number] | { point?: [number, number, number]; hole?: number };
        if (Array.isArray(c)) [this.params.centre, this.params.centreHole] = [c, null];
        else if (c.hole !== undefined) this.params.centreHole = c.hole;
        else if (c.point) [this.params.centre, this.params.centreHole] = [c.point, null];
      } else if (k === "edge_a") this.params.edge = v as number;
      else {
        const f = FIELDS.find((f) => f.key === k || f.wire === k);
        if (!f) throw new Error(`plan: unknown parameter "${k}"`);
        this.params.values[f.key] = v === null ? null : Number(v);
      }
    }
    this.syncForm();
  }

  private async runPlan(): Promise<string | null> {
    if (!this.mesh) return this.failNull("plan", "no mesh loaded: open a mesh first");
    const problems = checkRequest(this.params, this.mesh.edges.length);
    this.$(".errors").innerHTML = problems.map((p) => `<li>${esc(p)}</li>`).join("");
    if (problems.length) return this.failNull("plan", problems.join("; "), false);
    const kind = this.params.kind;
    this.setBusy(true, `Planning ${kind}…`);
    const bar = this.$<HTMLProgressElement>("progress");
    bar.hidden = false;
    bar.removeAttribute("value");
    try {
      const { json, ms } = await this.client!.plan(kind, kernelParams(this.params), (f, stage) => {
        bar.value = f;
        this.$(".stage").textContent = stage;
      });
      await this.showPath(json, `${fmt(ms / 1000, 2)} s`);
      await nextTask();
      void this.store?.saveState({ params: this.params, pathJson: json });
      await nextTask();
      await this.updateRobot();
      this.emit("mft-plan-done", { json, stats: this.pathInfo?.stats ?? null, ms });
      return json;
    } catch (e) {
      if (e instanceof Cancelled) {
        this.status("Planning cancelled");
        this.lastError = "planning cancelled";
        this.emit("mft-error", { stage: "plan", message: "planning cancelled" });
        return null;
      }
      return this.failNull("plan", e);
    } finally {
      bar.hidden = true;
      this.$(".stage").textContent = "";
      this.setBusy(false);
    }
  }

  /** Shows a path from its JSON text: the view draws it and answers its summary. */
  private async showPath(json: string, how: string): Promise<void> {
    const shown = ++this.pathShown;
    try {
      const info = await this.viewer!.showPath(json, this.showFlags());
      if (shown !== this.pathShown || !info) return;
      this.setPath(json, info);
      const n = info.stats.passes;
      this.status(`Planned ${info.kind}: ${n} ${n === 1 ? "pass" : "passes"} (${how})`);
    } catch (e) {
      this.fail("plan", e);
    }
  }

  /** Forgets the path (and clears it from the view). */
  private clearPath(): void {
    ++this.pathShown;
    void this.viewer?.showPath(null, this.showFlags());
    this.setPath(null, null);
  }

  private setPath(json: string | null, info: PathInfo | null): void {
    this.pathInfo = info;
    this.parsedPath = null;
    this.robot = null;
    this.robotError = null;
    this.pathJson = json;
    this.showResult();
    this.bridgePanel?.planChanged();
  }

  /** The current path, parsed on first use (the page itself needs only its summary). */
  get path(): PathJson | null {
    if (!this.parsedPath && this.pathJson) this.parsedPath = JSON.parse(this.pathJson) as PathJson;
    return this.parsedPath;
  }

  /** The "Robot" panel, when the page is served by mft-bridge (`#token=` or `?bridge=ws://…`, or the `bridge` attribute). */
  private startBridgePanel(): void {
    const url = bridgeUrl(location, this.getAttribute("bridge"));
    if (!url) return;
    this.$(".panel").insertAdjacentHTML("beforeend", BRIDGE_PANEL_HTML);
    this.bridgePanel = new BridgePanel(
      this.$(".robot"),
      url,
      () => this.timedToolpath(),
      () => this.pathJson !== null && !this.busy,
    );
  }

  /** The current plan linked and timed for the robot (as for KRL export): the poses the bridge streams. */
  private async timedToolpath(): Promise<{ poses: ToolPose[] }> {
    const k = await this.exportKrl();
    const path = JSON.parse(k.pathJson) as PathJson;
    if (!path.toolpath || path.toolpath.poses.length < 2) throw new Error("the robot program has no timed toolpath");
    return path.toolpath;
  }

  private krlParams(): Record<string, unknown> {
    return krlRequest(this.params, baseName(this.name));
  }

  private robot: KrlSummary | null = null;
  private robotError: string | null = null;
  private robotTimer = 0;

  /** Links, times and solves the plan for the robot (in the worker): cycle time and robot warnings. */
  private async updateRobot(): Promise<void> {
    const json = this.pathJson;
    this.robot = null;
    this.robotError = null;
    if (!json) return;
    try {
      const k = await this.client!.krlSummary(json, this.krlParams());
      if (this.pathJson === json) this.robot = k;
    } catch (e) {
      if (this.pathJson === json) this.robotError = e instanceof Error ? e.message : String(e);
    }
    this.showResult();
  }

  // ---- picking ------------------------------------------------------------

  private async onHit(h: Hit): Promise<void> {
    if (!this.mesh || this.busy) return;
    if ("edge" in h && this.mode === "edge") {
      if (
        this.params.kind === "point" &&
        this.params.edge !== null &&
        this.params.edge !== h.edge &&
        this.params.edgeB === null
      )
        this.params.edgeB = h.edge;
      else this.params.edge = h.edge;
      this.syncForm();
      this.status(`Reference edge #${this.params.edge}${this.params.edgeB ? `, edge B #${this.params.edgeB}` : ""}`);
      return;
    }
    const ray = "ray" in h ? h.ray : null;
    if (!ray) return;
    const hit = await this.client!.pick(ray.origin, ray.direction).catch(() => null);
    if (!hit) return;
    const p = hit.point;
    this.$(".readout").textContent =
      `face ${hit.face}  x ${fmt(p[0], 2)}  y ${fmt(p[1], 2)}  z ${fmt(p[2], 2)} mm  n (${hit.normal.map((c) => fmt(c, 3)).join(", ")})`;
    if (this.mode === "centre") {
      this.params.centre = p;
      this.params.centreHole = null;
      this.viewer!.mark(p, "centre", 0xe91e63);
      this.syncForm();
    } else {
      this.pickPoint = p;
      this.viewer!.mark(p, "read", 0x222222);
    }
  }

  // ---- DOM ----------------------------------------------------------------

  private $<T extends Element = HTMLElement>(sel: string): T {
    const el = this.root.querySelector<T>(sel);
    if (!el) throw new Error(`mft-planner: missing ${sel}`);
    return el;
  }

  private render(): void {
    const row = (f: (typeof FIELDS)[number]) =>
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
    this.root.innerHTML = html`<style>${CSS}</style>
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
        <option value="mm">millimetres</option><option value="m">metres</option><option value="in">inches</option></select></div>
      <div class="hint" style="margin-top:6px">Edges (click one, or click it in the view):</div>
      <div class="edges" role="group" aria-label="Reference edge"></div>
      <div class="caps"></div>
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

  private bind(): void {
    const input = this.$<HTMLInputElement>("input.open");
    input.addEventListener("change", () => {
      const f = input.files?.[0];
      if (f) void this.openFile(f);
      input.value = "";
    });
    const view = this.$(".view");
    view.addEventListener("dragover", (e) => {
      e.preventDefault();
      view.classList.add("dragging");
    });
    view.addEventListener("dragleave", () => view.classList.remove("dragging"));
    view.addEventListener("drop", (e) => {
      e.preventDefault();
      view.classList.remove("dragging");
      const f = e.dataTransfer?.files[0];
      if (f) void this.openFile(f);
    });
    this.root.querySelectorAll<HTMLButtonElement>(".modes button").forEach((b) =>
      b.addEventListener("click", () => {
        this.mode = b.dataset.mode as Mode;
        this.root.querySelectorAll(".modes button").forEach((o) => o.setAttribute("aria-pressed", String(o === b)));
      }),
    );
    this.$<HTMLSelectElement>("#units").addEventListener("change", () => {
      if (this.blob) void this.openBlob(this.blob, this.name, true);
    });
    this.$<HTMLSelectElement>("#kind").addEventListener("change", (e) => {
      this.params.kind = (e.target as HTMLSelectElement).value as PathKind;
      if (this.params.kind === "spiral") this.setMode("centre");
      else this.setMode("edge");
      this.syncForm();
    });
    for (const id of ["edge", "edgeB"] as const)
      this.$<HTMLSelectElement>(`#${id}`).addEventListener("change", (e) => {
        const v = (e.target as HTMLSelectElement).value;
        this.params[id] = v === "" ? null : Number(v);
        this.syncForm();
      });
    this.$<HTMLSelectElement>("#centreOf").addEventListener("change", (e) => {
      const v = (e.target as HTMLSelectElement).value;
      this.params.centreHole = v === "point" ? null : Number(v);
      this.syncForm();
    });
    ["cx", "cy", "cz"].forEach((id, i) =>
      this.$<HTMLInputElement>(`#${id}`).addEventListener("change", (e) => {
        const v = Number((e.target as HTMLInputElement).value);
        const c = this.params.centre ?? [0, 0, 0];
        if (Number.isFinite(v)) c[i] = v;
        this.params.centre = c;
        this.viewer?.mark(c, "centre", 0xe91e63);
      }),
    );
    for (const f of FIELDS) {
      const el = this.$<HTMLInputElement>(`#f-${f.key}`);
      el.addEventListener("input", () => {
        const err = checkField(f, el.value);
        el.setAttribute("aria-invalid", String(err !== null));
        el.title = err ?? f.help;
        if (!err) {
          this.params.values[f.key] = el.value.trim() === "" ? null : Number(el.value);
          void this.store?.saveState({ params: this.params });
          if (f.group === "motion" && this.pathJson) {
            clearTimeout(this.robotTimer);
            this.robotTimer = window.setTimeout(() => void this.updateRobot(), 400);
          }
        }
      });
      el.addEventListener("keydown", (e) => {
        if (e.key === "Enter") void this.runPlan();
      });
    }
    this.$(".plan").addEventListener("click", () => void this.runPlan());
    this.$(".cancel").addEventListener("click", () => this.cancel());
    this.$(".message .close").addEventListener("click", () => this.hideMessage());
    for (const c of [".show-normals", ".show-frames"])
      this.$(c).addEventListener("change", () => this.viewer?.restyle(this.showFlags()));
    this.$(".export-json").addEventListener("click", () => {
      if (this.pathJson) download(this.root, `${baseName(this.name)}.path.json`, this.pathJson, "application/json");
    });
    this.$(".export-csv").addEventListener("click", () => void this.downloadCsv());
    this.$(".export-krl").addEventListener("click", () => void this.downloadKrl());
  }

  /** The robot program's timed poses as CSV, or the path points before there is one. */
  private async downloadCsv(): Promise<void> {
    try {
      if (this.robot) {
        const k = await this.exportKrl();
        download(this.root, `${k.name}.csv`, k.csv, "text/csv");
      } else if (this.path) download(this.root, `${baseName(this.name)}.points.csv`, toCsv(this.path), "text/csv");
    } catch (e) {
      this.fail("export", e);
    }
  }

  /** Every module of the KRL program (.src and .dat). */
  private async downloadKrl(): Promise<void> {
    try {
      const k = await this.exportKrl();
      for (const f of k.files) download(this.root, f.name, f.text);
    } catch (e) {
      this.fail("export", e);
    }
  }

  private setMode(m: Mode): void {
    this.mode = m;
    this.root
      .querySelectorAll<HTMLButtonElement>(".modes button")
      .forEach((b) => b.setAttribute("aria-pressed", String(b.dataset.mode === m)));
  }

  private showFlags() {
    return {
      normals: this.root.querySelector<HTMLInputElement>(".show-normals")?.checked ?? false,
      frames: this.root.querySelector<HTMLInputElement>(".show-frames")?.checked ?? false,
    };
  }

  /** Puts `this.params` into the form and the view. */
  private syncForm(): void {
    const p = this.params;
    this.$<HTMLSelectElement>("#kind").value = p.kind;
    const edges = this.mesh?.edges ?? [];
    const opts = (sel: number | null) =>
      `<option value="">—</option>` +
      edges
        .map(
          (e) => `<option value="${e.id}"${e.id === sel ? " selected" : ""}>#${e.id} (${fmt(e.length, 0)} mm)</option>`,
        )
        .join("");
    this.$("#edge").innerHTML = opts(p.edge);
    this.$("#edgeB").innerHTML = opts(p.edgeB);
    const holes = (this.mesh?.loops ?? []).filter((l) => l.kind === "hole").length;
    this.$("#centreOf").innerHTML =
      `<option value="point">Picked point</option>` +
      Array.from(
        { length: holes },
        (_, i) =>
          `<option value="${i + 1}"${p.centreHole === i + 1 ? " selected" : ""}>Hole #${i + 1} barycentre</option>`,
      ).join("");
    this.root
      .querySelectorAll<HTMLInputElement>("#cx, #cy, #cz")
      .forEach((el) => (el.disabled = p.centreHole !== null));
    ["cx", "cy", "cz"].forEach(
      (id, i) => (this.$<HTMLInputElement>(`#${id}`).value = p.centre ? fmt(p.centre[i]!, 1).replace(/,/g, "") : ""),
    );
    for (const f of FIELDS) {
      const el = this.$<HTMLInputElement>(`#f-${f.key}`);
      if (this.root.activeElement !== el) {
        const v = f.key in p.values ? p.values[f.key] : f.value;
        el.value = v === null || v === undefined ? "" : String(v);
      }
    }
    this.root
      .querySelectorAll<HTMLElement>("[data-kinds]")
      .forEach((r) => (r.hidden = !(r.dataset.kinds ?? "").split(" ").includes(p.kind)));
    this.root
      .querySelectorAll<HTMLButtonElement>(".edges button")
      .forEach((b) =>
        b.setAttribute("aria-pressed", String(Number(b.dataset.edge) === p.edge || Number(b.dataset.edge) === p.edgeB)),
      );
    this.viewer?.highlight(p.edge, p.kind === "point" ? p.edgeB : null);
    void this.store?.saveState({ params: p });
  }

  private showMesh(): void {
    const m = this.mesh!;
    this.$(".empty").hidden = true;
    this.$(".file").textContent = `${m.name} · ${m.triangles.toLocaleString("en-GB")} triangles`;
    const holes = m.loops.filter((l) => l.kind === "hole").length;
    const [lo, hi] = m.bbox;
    const drawn =
      m.displayTriangles < m.triangles
        ? `<dt>Drawn</dt><dd title="The view shows a simplified copy; picking and planning use every triangle">${m.displayTriangles.toLocaleString("en-GB")} (simplified)</dd>`
        : "";
    this.$(".part-stats").innerHTML = html`<dt>Triangles</dt><dd>${m.triangles.toLocaleString("en-GB")}</dd>${drawn}
      <dt>Area</dt><dd>${fmt(m.area / 1e6, 3)} m²</dd><dt>Size</dt><dd>${[0, 1, 2].map((i) => fmt(hi[i]! - lo[i]!, 0)).join(" × ")} mm</dd>
      <dt>Edges · holes</dt><dd>${m.edges.length} · ${holes}</dd>`;
    const edges = this.$(".edges");
    edges.innerHTML = m.edges
      .map((e) => `<button data-edge="${e.id}" aria-pressed="false">#${e.id} · ${fmt(e.length, 0)} mm</button>`)
      .join("");
    edges.querySelectorAll<HTMLButtonElement>("button").forEach((b) =>
      b.addEventListener("click", () => {
        this.params.edge = Number(b.dataset.edge);
        this.syncForm();
      }),
    );
    this.showResult();
  }

  private showCaps(): void {
    if (!this.caps) return;
    const missing = Object.entries(this.caps)
      .filter(([, v]) => !v)
      .map(([k]) => k);
    this.$(".caps").textContent = missing.length ? `Not in this build yet: ${missing.join(", ")}` : "";
  }

  private showResult(): void {
    const dl = this.$(".result");
    const path = this.pathInfo;
    ["export-krl", "export-json", "export-csv"].forEach(
      (c) => (this.$<HTMLButtonElement>(`.${c}`).disabled = !path || this.busy),
    );
    if (!path) dl.innerHTML = "<dt>No plan yet</dt><dd></dd>";
    else {
      const s = path.stats;
      dl.innerHTML = html`<dt>Kind</dt><dd>${path.kind}</dd><dt>Passes</dt><dd>${s.passes}</dd><dt>Segments</dt><dd>${s.segments}</dd>
        <dt>Points</dt><dd>${s.points.toLocaleString("en-GB")}</dd><dt>Length</dt><dd>${fmt(s.length / 1000, 3)} m</dd>
        <dt>Cycle time</dt><dd>${this.robot ? fmt(this.robot.cycleTime, 1) + " s" : s.cycleTime !== null ? fmt(s.cycleTime, 1) + " s" : this.robotError ? "— (no robot program)" : "…"}</dd>
        ${this.robot ? `<dt>Robot poses · S</dt><dd>${this.robot.poses.toLocaleString("en-GB")} · 'B${this.robot.status.toString(2).padStart(3, "0")}'</dd>` : ""}`;
    }
    const items: { text: string; kind: "warning" | "repair"; at?: [number, number, number] }[] = [];
    for (const w of this.mesh?.warnings ?? []) items.push({ text: w, kind: "warning" });
    for (const w of path?.warnings ?? []) items.push({ ...w, kind: "warning" });
    if (this.robotError) items.push({ text: `Robot program: ${this.robotError}`, kind: "warning" });
    for (const w of this.robot?.warnings ?? []) items.push(this.robotWarning(w));
    for (const r of this.mesh?.repairs ?? []) items.push({ text: r, kind: "repair" });
    const ul = this.$(".warnings");
    ul.innerHTML = items
      .map(
        (w, i) =>
          `<li class="${w.kind}"><button data-i="${i}">${w.kind === "repair" ? "Repaired: " : "⚠ "}${esc(w.text)}</button></li>`,
      )
      .join("");
    ul.querySelectorAll<HTMLButtonElement>("button").forEach((b) =>
      b.addEventListener("click", () => {
        const w = items[Number(b.dataset.i)];
        if (w?.at) {
          this.viewer?.focus(w.at);
          this.viewer?.mark(w.at, "warning", 0xff9800);
        }
        this.status(w?.text ?? "");
      }),
    );
  }

  /** A robot warning (poses are in the robot base frame, so it has no place on the part). */
  private robotWarning(w: string): { text: string; kind: "warning" } {
    return { text: w, kind: "warning" };
  }

  private setBusy(b: boolean, text?: string): void {
    this.busy = b;
    this.$<HTMLButtonElement>(".plan").disabled = b;
    this.$<HTMLButtonElement>(".cancel").disabled = !b;
    this.$<HTMLInputElement>("input.open").disabled = b;
    if (text) this.status(text);
    this.showResultButtons();
  }

  private showResultButtons(): void {
    ["export-krl", "export-json", "export-csv"].forEach(
      (c) => (this.$<HTMLButtonElement>(`.${c}`).disabled = !this.pathJson || this.busy),
    );
    this.bridgePanel?.planChanged();
  }

  private status(text: string): void {
    this.$(".stage-top").textContent = text;
  }

  private hideMessage(): void {
    this.$(".message").hidden = true;
  }

  private fail(stage: string, e: unknown, show = true): void {
    const message = e instanceof Error ? e.message : String(e);
    this.lastError = message;
    if (show) {
      const box = this.$(".message");
      box.className = "message";
      box.querySelector(".text")!.textContent = message;
      box.hidden = false;
    }
    this.status(stage === "load" ? "Could not open the file" : `Could not ${stage}`);
    this.emit("mft-error", { stage, message });
  }

  private failNull(stage: string, e: unknown, show = true): null {
    this.fail(stage, e, show);
    return null;
  }

  private emit(type: string, detail: unknown): void {
    this.dispatchEvent(new CustomEvent(type, { detail, bubbles: true, composed: true }));
  }

  /** Last point read from the surface (Read point mode). */
  get readPoint(): [number, number, number] | null {
    return this.pickPoint;
  }
}

/** Defines `<mft-planner>` once. */
export function define(tag = "mft-planner"): void {
  if (!customElements.get(tag)) customElements.define(tag, MftPlanner);
}
