// The page's side of the worker: promise calls, progress, and cancel
// (terminate the worker, start a fresh one, reload the mesh into it).
import type {
  Capabilities,
  Krl,
  KrlSummary,
  LoadOptions,
  MeshBuffers,
  MeshSummary,
  PathKind,
  Pick,
  Reply,
  Request,
} from "./protocol";

type Pending = {
  resolve: (v: { value: unknown; ms: number }) => void;
  reject: (e: Error) => void;
  progress?: (fraction: number, stage: string) => void;
};

type Body = Request extends infer R ? (R extends { id: number } ? Omit<R, "id"> : never) : never;

export class Cancelled extends Error {
  constructor() {
    super("cancelled");
    this.name = "Cancelled";
  }
}

export class KernelClient {
  private worker!: Worker;
  private next = 1;
  private pending = new Map<number, Pending>();
  private mesh: { blob: Blob; name: string; options: LoadOptions } | null = null;
  /** Cap on drawn triangles (the wasm default when undefined). */
  displayTriangles: number | undefined;
  private meshLoaded: Promise<unknown> | null = null;
  private displayKeys = 0;

  /** `toView`, when given, receives one end of a channel whose other end
   *  the planning worker gets: loaded parts' display buffers go through it
   *  straight to the render worker (a fresh channel for each fresh worker). */
  constructor(
    private readonly makeWorker: () => Worker,
    private readonly toView: ((port: MessagePort) => void) | null = null,
  ) {
    this.start();
  }

  private start(): void {
    this.worker = this.makeWorker();
    if (this.toView) {
      const ch = new MessageChannel();
      this.worker.postMessage({ id: 0, op: "display", port: ch.port1 } satisfies Request, [ch.port1]);
      this.toView(ch.port2);
    }
    this.worker.onmessage = (ev: MessageEvent<Reply>) => this.receive(ev.data);
    this.worker.onerror = (ev: ErrorEvent) => {
      ev.preventDefault();
      const err = new Error(`planning worker failed: ${ev.message || "could not start (is the wasm file reachable?)"}`);
      for (const p of this.pending.values()) p.reject(err);
      this.pending.clear();
    };
  }

  private receive(r: Reply): void {
    const p = this.pending.get(r.id);
    if (!p) return;
    if ("progress" in r) {
      p.progress?.(r.progress, r.stage);
      return;
    }
    this.pending.delete(r.id);
    if (r.ok) p.resolve({ value: r.value, ms: r.ms });
    else p.reject(new Error(r.error));
  }

  private call(body: Body, transfer: Transferable[] = [], progress?: Pending["progress"]) {
    const id = this.next++;
    return new Promise<{ value: unknown; ms: number }>((resolve, reject) => {
      this.pending.set(id, { resolve, reject, progress });
      this.worker.postMessage({ ...body, id }, transfer);
    });
  }

  async capabilities(): Promise<Capabilities> {
    return (await this.call({ op: "init" })).value as Capabilities;
  }

  /** Loads a mesh. A Blob (or File) goes to the worker by reference, so
   *  even a 50 MB file costs the page no copy; kept to reload after a cancel.
   *  With a render port the display buffers go to the view under
   *  `displayKey` and the mesh returned has none. */
  async load(
    blob: Blob,
    name: string,
    options: LoadOptions = {},
  ): Promise<{ mesh: MeshSummary & Partial<MeshBuffers>; displayKey: number | null; ms: number }> {
    this.mesh = null;
    const displayKey = this.toView ? ++this.displayKeys : null;
    const display = displayKey === null ? "reply" : { key: displayKey };
    const job = this.call({ op: "load", blob, name, options, displayTriangles: this.displayTriangles, display });
    this.meshLoaded = job;
    const { value, ms } = await job;
    this.mesh = { blob, name, options };
    return { mesh: value as MeshSummary & Partial<MeshBuffers>, displayKey, ms };
  }

  async plan(kind: PathKind, params: Record<string, unknown>, progress?: Pending["progress"]) {
    await this.meshLoaded?.catch(() => undefined);
    const { value, ms } = await this.call({ op: "plan", kind, params }, [], progress);
    return { json: value as string, ms };
  }

  async krl(json: string, params: Record<string, unknown>): Promise<Krl> {
    return (await this.call({ op: "krl", json, params })).value as Krl;
  }

  /** As `krl`, but only what the page shows (cycle time, poses, status, warnings). */
  async krlSummary(json: string, params: Record<string, unknown>): Promise<KrlSummary> {
    return (await this.call({ op: "krl", json, params, summary: true })).value as KrlSummary;
  }

  async pick(origin: [number, number, number], direction: [number, number, number]): Promise<Pick | null> {
    return (await this.call({ op: "pick", origin, direction })).value as Pick | null;
  }

  /** Stops whatever the worker is doing; the mesh is reloaded into a fresh worker. */
  cancel(): void {
    this.worker.terminate();
    for (const p of this.pending.values()) p.reject(new Cancelled());
    this.pending.clear();
    this.start();
    if (this.mesh) {
      const { blob, name, options } = this.mesh;
      this.meshLoaded = this.call({
        op: "load",
        blob,
        name,
        options,
        displayTriangles: this.displayTriangles,
        display: "none",
      }).catch(() => undefined);
    }
  }

  dispose(): void {
    this.worker.terminate();
    this.pending.clear();
  }
}
