// The results panel: the part's figures and the build's missing kernels (Part
// section), the plan's and its robot program's figures with every warning
// and repair (Result), and the Export buttons.
import { baseName, download, toCsv } from "./exports";
import type { Capabilities, Krl, KrlSummary, MeshSummary, PathInfo, PathJson } from "./protocol";
import { esc, fmt, html, Panel } from "./template";
import type { View } from "./view";

const EXPORTS = [".export-krl", ".export-json", ".export-csv"];

/** What the panel asks of the element. */
export interface ResultsHost {
  /** The view: a clicked warning is shown on the part. */
  view(): View | null;
  status(text: string): void;
  fail(stage: string, e: unknown): void;
  /** The current path as text, and parsed (null before a plan). */
  pathJson(): string | null;
  path(): PathJson | null;
  /** The part's file name. */
  fileName(): string;
  /** The KRL program of the current plan. */
  exportKrl(): Promise<Krl>;
}

export class ResultsPanel extends Panel<ResultsHost> {
  /** The current plan's robot program (cycle time, poses, warnings), or why there is none. */
  robot: KrlSummary | null = null;
  robotError: string | null = null;

  /** Listens to the Export buttons (after the markup is made). */
  bind(): void {
    this.$(".export-json").addEventListener("click", () => {
      const json = this.host.pathJson();
      if (json) download(this.root, `${baseName(this.host.fileName())}.path.json`, json, "application/json");
    });
    this.$(".export-csv").addEventListener("click", () => void this.downloadCsv());
    this.$(".export-krl").addEventListener("click", () => void this.downloadKrl());
  }

  /** The robot program's timed poses as CSV, or the path points before there is one. */
  private async downloadCsv(): Promise<void> {
    try {
      if (this.robot) {
        const k = await this.host.exportKrl();
        download(this.root, `${k.name}.csv`, k.csv, "text/csv");
        return;
      }
      const path = this.host.path();
      if (path) download(this.root, `${baseName(this.host.fileName())}.points.csv`, toCsv(path), "text/csv");
    } catch (e) {
      this.host.fail("export", e);
    }
  }

  /** Every module of the KRL program (.src and .dat). */
  private async downloadKrl(): Promise<void> {
    try {
      const k = await this.host.exportKrl();
      for (const f of k.files) download(this.root, f.name, f.text);
    } catch (e) {
      this.host.fail("export", e);
    }
  }

  /** Says which kernels this build lacks. */
  showCaps(caps: Capabilities): void {
    const missing = Object.entries(caps)
      .filter(([, v]) => !v)
      .map(([k]) => k);
    this.$(".caps").textContent = missing.length ? `Not in this build yet: ${missing.join(", ")}` : "";
  }

  /** The part's figures in the Part section. */
  showPart(m: MeshSummary): void {
    const holes = m.loops.filter((l) => l.kind === "hole").length;
    const [lo, hi] = m.bbox;
    const drawn =
      m.displayTriangles < m.triangles
        ? `<dt>Drawn</dt><dd title="The view shows a simplified copy; picking and planning use every triangle">${m.displayTriangles.toLocaleString("en-GB")} (simplified)</dd>`
        : "";
    this.$(".part-stats").innerHTML = html`<dt>Triangles</dt><dd>${m.triangles.toLocaleString("en-GB")}</dd>${drawn}
      <dt>Area</dt><dd>${fmt(m.area / 1e6, 3)} m²</dd><dt>Size</dt><dd>${[0, 1, 2].map((i) => fmt(hi[i]! - lo[i]!, 0)).join(" × ")} mm</dd>
      <dt>Edges · holes</dt><dd>${m.edges.length} · ${holes}</dd>`;
  }

  /** Enables the Export buttons while there is a plan and nothing runs. */
  enableExports(on: boolean): void {
    for (const c of EXPORTS) this.$<HTMLButtonElement>(c).disabled = !on;
  }

  /** The Result section: the plan's figures (and its robot program's), then
   *  the part's, the plan's and the robot program's warnings and the part's repairs. */
  show(mesh: MeshSummary | null, path: PathInfo | null, busy: boolean): void {
    const dl = this.$(".result");
    this.enableExports(path !== null && !busy);
    if (!path) dl.innerHTML = "<dt>No plan yet</dt><dd></dd>";
    else {
      const s = path.stats;
      dl.innerHTML = html`<dt>Kind</dt><dd>${path.kind}</dd><dt>Passes</dt><dd>${s.passes}</dd><dt>Segments</dt><dd>${s.segments}</dd>
        <dt>Points</dt><dd>${s.points.toLocaleString("en-GB")}</dd><dt>Length</dt><dd>${fmt(s.length / 1000, 3)} m</dd>
        <dt>Cycle time</dt><dd>${this.robot ? fmt(this.robot.cycleTime, 1) + " s" : s.cycleTime !== null ? fmt(s.cycleTime, 1) + " s" : this.robotError ? "— (no robot program)" : "…"}</dd>
        ${this.robot ? `<dt>Robot poses · S</dt><dd>${this.robot.poses.toLocaleString("en-GB")} · 'B${this.robot.status.toString(2).padStart(3, "0")}'</dd>` : ""}`;
    }
    // Robot warnings have no place on the part (their poses are in the robot base frame).
    const items: { text: string; kind: "warning" | "repair"; at?: [number, number, number] }[] = [];
    for (const w of mesh?.warnings ?? []) items.push({ text: w, kind: "warning" });
    for (const w of path?.warnings ?? []) items.push({ ...w, kind: "warning" });
    if (this.robotError) items.push({ text: `Robot program: ${this.robotError}`, kind: "warning" });
    for (const w of this.robot?.warnings ?? []) items.push({ text: w, kind: "warning" });
    for (const r of mesh?.repairs ?? []) items.push({ text: r, kind: "repair" });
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
        const view = this.host.view();
        if (w?.at) {
          view?.focus(w.at);
          view?.mark(w.at, "warning", 0xff9800);
        }
        this.host.status(w?.text ?? "");
      }),
    );
  }
}
