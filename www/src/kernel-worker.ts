// The planning worker: owns the wasm module and the loaded part, so loading,
// planning and picking never block the page. Cancel = terminate and restart.
/// <reference lib="webworker" />
import init, { Planner, capabilities } from "../pkg/mft.js";
import wasmUrl from "../pkg/mft_bg.wasm?url";
import type { Display, DisplayMessage, Krl, KrlSummary, MeshView, Reply, Request } from "./protocol";

declare const self: DedicatedWorkerGlobalScope;

let ready: Promise<Planner> | null = null;
/** The view's port (the render worker, or the page when the view draws there). */
let displayPort: MessagePort | null = null;

function planner(): Promise<Planner> {
  if (!ready) ready = init({ module_or_path: wasmUrl }).then(() => new Planner());
  return ready;
}

function post(reply: Reply, transfer: Transferable[] = []): void {
  self.postMessage(reply, transfer);
}

function message(e: unknown): string {
  if (e instanceof Error) return e.message;
  return String(e);
}

/** Sends a loaded part's display buffers where the page asked (transferred,
 *  never copied) and returns what goes in the reply. */
function route(mesh: MeshView, display: Display | undefined): unknown {
  if (!display || display === "reply" || (typeof display === "object" && !displayPort)) return mesh;
  const { positions, normals, indices, ...summary } = mesh;
  if (typeof display === "object") {
    const msg: DisplayMessage = {
      key: display.key,
      mesh: { positions, normals, indices, bbox: summary.bbox, loops: summary.loops, edges: summary.edges },
    };
    displayPort!.postMessage(msg, [positions.buffer, normals.buffer, indices.buffer] as ArrayBuffer[]);
  }
  return summary;
}

/** Typed arrays inside a value, to transfer instead of copy. */
function buffers(value: unknown, out: Transferable[] = []): Transferable[] {
  if (ArrayBuffer.isView(value)) out.push(value.buffer as ArrayBuffer);
  else if (Array.isArray(value)) value.forEach((v) => buffers(v, out));
  else if (value && typeof value === "object") Object.values(value).forEach((v) => buffers(v, out));
  return out;
}

self.onmessage = async (ev: MessageEvent<Request>) => {
  const req = ev.data;
  if (req.op === "display") {
    displayPort?.close();
    displayPort = req.port;
    return;
  }
  const t0 = performance.now();
  try {
    const p = await planner();
    let value: unknown;
    switch (req.op) {
      case "init":
        value = capabilities();
        break;
      case "load":
        value = route(
          p.loadMesh(
            new Uint8Array(await req.blob.arrayBuffer()),
            req.name,
            req.options,
            req.displayTriangles,
          ) as MeshView,
          req.display,
        );
        break;
      case "plan":
        value = p.plan(req.kind, req.params, (progress: number, stage: string) =>
          post({ id: req.id, progress, stage }),
        );
        break;
      case "krl":
        value = p.exportKrl(req.json, req.params);
        if (req.summary) {
          // Megabytes of program text would be copied onto the page's thread.
          const { name, cycleTime, status, poses, warnings } = value as Krl;
          value = { name, cycleTime, status, poses, warnings } satisfies KrlSummary;
        }
        break;
      case "pick":
        value = p.pick(...req.origin, ...req.direction);
        break;
    }
    post({ id: req.id, ok: true, value, ms: performance.now() - t0 }, buffers(value));
  } catch (e) {
    post({ id: req.id, ok: false, error: message(e) });
  }
};
