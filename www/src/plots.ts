// The robot program's plots in the side panel: the six joint angles over
// the program time within their limits, and the TCP speed against the set
// speed, as SVG lines the view server thinned out (a few hundred points a
// line, view-server.ts), so the page only places them. A marker follows the
// timeline; a click on a plot moves the timeline there.
import { Panel, fmt } from "./template";
import type { PlotData } from "./protocol";

export interface PlotsHost {
  seek(t: number): void;
}

const W = 300;
const JOINT_H = 26;
const SPEED_H = 60;
const COLOURS = ["#d62728", "#2ca02c", "#1f77b4", "#9467bd", "#ff7f0e", "#17becf"];

export class Plots extends Panel<PlotsHost> {
  private end = 0;

  bind(): void {
    for (const sel of [".plots .joints-plot", ".plots .speed-plot"]) {
      const svg = this.$<SVGSVGElement>(sel);
      svg.addEventListener("click", (e) => {
        const r = svg.getBoundingClientRect();
        if (this.end > 0 && r.width > 0) this.host.seek((Math.max(0, e.clientX - r.left) / r.width) * this.end);
      });
    }
  }

  /** Draws the plots of a program, or hides them (null). */
  show(d: PlotData | null): void {
    const box = this.$(".plots");
    box.hidden = d === null;
    if (!d) return;
    this.end = d.end;
    const x = (t: number) => (d.end > 0 ? (t / d.end) * W : 0);
    const line = (pts: number[], y: (v: number) => number, colour: string, dash = "") => {
      const xy: string[] = [];
      for (let i = 0; i + 1 < pts.length; i += 2) xy.push(`${x(pts[i]!).toFixed(1)},${y(pts[i + 1]!).toFixed(1)}`);
      return `<polyline fill="none" stroke="${colour}" stroke-width="1" ${dash} points="${xy.join(" ")}"/>`;
    };
    const rows = d.joints.map((pts, k) => {
      const [lo, hi] = d.limits[k] ?? [-180, 180];
      const top = k * JOINT_H;
      const y = (v: number) => top + 2 + ((hi - v) / (hi - lo || 1)) * (JOINT_H - 4);
      return (
        `<rect x="0" y="${top + 2}" width="${W}" height="${JOINT_H - 4}" fill="#f3f5f8" stroke="#c9d1db" stroke-dasharray="3 2"/>` +
        line(pts, y, COLOURS[k] ?? "#333") +
        `<text x="3" y="${top + 12}" font-size="9">A${k + 1} ${fmt(lo, 0)}..${fmt(hi, 0)}°</text>`
      );
    });
    const joints = this.$<SVGSVGElement>(".plots .joints-plot");
    joints.setAttribute("viewBox", `0 0 ${W} ${6 * JOINT_H}`);
    joints.innerHTML = rows.join("") + `<line class="marker" y1="0" y2="${6 * JOINT_H}" stroke="#111"/>`;
    const top = Math.max(d.set, ...d.speed.filter((_, i) => i % 2 === 1)) * 1.1 || 1;
    const ys = (v: number) => SPEED_H - 2 - (v / top) * (SPEED_H - 4);
    const speed = this.$<SVGSVGElement>(".plots .speed-plot");
    speed.setAttribute("viewBox", `0 0 ${W} ${SPEED_H}`);
    speed.innerHTML =
      line([0, d.set, d.end, d.set], ys, "#888", 'stroke-dasharray="4 3"') +
      line(d.speed, ys, "#0b63c4") +
      `<text x="3" y="10" font-size="9">TCP speed (set ${fmt(d.set, 0)} mm/s, peak ${fmt(top / 1.1, 0)})</text>` +
      `<line class="marker" y1="0" y2="${SPEED_H}" stroke="#111"/>`;
    this.mark(0);
  }

  /** The marker at path time t. */
  mark(t: number): void {
    const x = this.end > 0 ? ((t / this.end) * W).toFixed(1) : "0";
    this.root.querySelectorAll(".plots .marker").forEach((m) => {
      m.setAttribute("x1", x);
      m.setAttribute("x2", x);
    });
  }
}
