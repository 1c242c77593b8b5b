// The robot program's timeline under the view: play, pause, scrub, speed,
// and the current path time, pose and joints. It only shows what the view
// reports (view-server.ts moves the robot, in the render worker or on the
// page's fallback view) and sends it the user's moves.
import { Panel, fmt } from "./template";
import type { TimeReport, View } from "./view";

export interface TimelineHost {
  view(): View | null;
  /** The timeline moved to path time t. */
  moved(t: number): void;
}

export class Timeline extends Panel<TimelineHost> {
  private playing = false;
  private end = 0;
  /** The scrubber is being dragged: reports do not move it meanwhile. */
  private dragging = false;

  bind(): void {
    const scrub = this.$<HTMLInputElement>(".timeline .scrub");
    this.$(".timeline .play").addEventListener("click", () => this.toggle());
    scrub.addEventListener("pointerdown", () => (this.dragging = true));
    scrub.addEventListener("pointerup", () => (this.dragging = false));
    scrub.addEventListener("input", () => {
      const view = this.host.view();
      if (!view) return;
      if (this.playing) view.pause();
      void view.seek(Number(scrub.value)).catch(() => undefined);
    });
    this.$<HTMLSelectElement>(".timeline .speed").addEventListener("change", () => {
      if (this.playing) this.host.view()?.play(this.speed);
    });
  }

  /** Playback speed, times real time. */
  get speed(): number {
    return Number(this.$<HTMLSelectElement>(".timeline .speed").value) || 1;
  }

  private toggle(): void {
    const view = this.host.view();
    if (!view) return;
    if (this.playing) view.pause();
    else view.play(this.speed);
  }

  /** Shows the view's report: the timeline hides when there is no robot. */
  update(r: TimeReport): void {
    const bar = this.$(".timeline");
    const host = bar.parentElement;
    const s = r.state;
    bar.hidden = s === null;
    host?.classList.toggle("has-robot", s !== null);
    if (!s) return;
    this.playing = r.playing;
    const play = this.$(".timeline .play");
    play.textContent = r.playing ? "❚❚" : "▶";
    play.setAttribute("aria-label", r.playing ? "Pause" : "Play");
    const scrub = this.$<HTMLInputElement>(".timeline .scrub");
    if (r.end !== this.end) {
      this.end = r.end;
      scrub.max = String(r.end);
    }
    if (!this.dragging) scrub.value = String(s.t);
    this.host.moved(s.t);
    this.$(".timeline .clock").textContent = `${fmt(s.t, 2)} / ${fmt(r.end, 2)} s`;
    const [x, y, z, a, b, c] = s.tcp.map((v, k) => fmt(v, k < 3 ? 1 : 2));
    const joints = s.joints.map((v, k) => `A${k + 1} ${fmt(v, 2)}`).join("  ");
    this.$(".timeline .pose").textContent = `pose ${s.pose}  X ${x} Y ${y} Z ${z} A ${a} B ${b} C ${c}`;
    this.$(".timeline .joints").textContent = joints;
  }
}
