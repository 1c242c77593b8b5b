// The render worker's stand-in for the page's canvas: what OrbitControls
// and the scene's picking listen to there (the page forwards its events).
import type { ForwardedEvent } from "./protocol";

type Listener = (e: ForwardedEvent & { preventDefault(): void; stopPropagation(): void }) => void;

/** The canvas as OrbitControls and the click handler see it in the render
 *  worker: an event target fed with the page's forwarded events, its own
 *  `ownerDocument` (so the controls' document listeners get them too). */
export class EventSurface {
  private listeners = new Map<string, Set<Listener>>();
  readonly style: Record<string, string> = {};
  clientWidth = 1;
  clientHeight = 1;

  get ownerDocument(): EventSurface {
    return this;
  }

  addEventListener(type: string, f: Listener): void {
    let set = this.listeners.get(type);
    if (!set) this.listeners.set(type, (set = new Set()));
    set.add(f);
  }

  removeEventListener(type: string, f: Listener): void {
    this.listeners.get(type)?.delete(f);
  }

  dispatch(e: ForwardedEvent): void {
    const ev = { ...e, pageX: e.clientX, pageY: e.clientY, preventDefault() {}, stopPropagation() {} };
    for (const f of [...(this.listeners.get(e.type) ?? [])]) f(ev);
  }

  getBoundingClientRect(): DOMRect {
    const w = this.clientWidth;
    const h = this.clientHeight;
    return { left: 0, top: 0, x: 0, y: 0, width: w, height: h, right: w, bottom: h, toJSON: () => ({}) };
  }

  setPointerCapture(): void {}
  releasePointerCapture(): void {}
  hasPointerCapture(): boolean {
    return false;
  }
  focus(): void {}
  getRootNode(): EventSurface {
    return this;
  }
}
