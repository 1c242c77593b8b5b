// Messages between the page and the planning worker (worker.ts), and the
// shapes the wasm surface (src/wasm.rs) returns.

export type PathKind = "raster" | "curve" | "point" | "spiral";

export interface LoopView {
  kind: "outer" | "hole";
  length: number;
  points: Float32Array;
}

export interface EdgeView {
  id: number;
  length: number;
  points: Float32Array;
}

/** The part as the page keeps it: everything but the big display buffers. */
export interface MeshSummary {
  name: string;
  triangles: number;
  /** Triangles in the drawn buffers (fewer than `triangles` for a big part). */
  displayTriangles: number;
  area: number;
  bbox: [[number, number, number], [number, number, number]];
  loops: LoopView[];
  edges: EdgeView[];
  repairs: string[];
  warnings: string[];
}

/** The drawn triangles (a simplified copy for a big part). */
export interface MeshBuffers {
  positions: Float32Array;
  normals: Float32Array;
  indices: Uint32Array;
}

/** The part as the wasm `loadMesh` returns it. */
export type MeshView = MeshSummary & MeshBuffers;

/** What the view draws of a part. */
export interface MeshShape extends MeshBuffers {
  bbox: MeshSummary["bbox"];
  loops: LoopView[];
  edges: EdgeView[];
}

/** Where the planning worker sends a loaded part's display buffers: in its
 *  reply (the default), to the render worker's port under `key`, or nowhere. */
export type Display = "reply" | "none" | { key: number };

export interface Pick {
  face: number;
  t: number;
  point: [number, number, number];
  normal: [number, number, number];
}

/** The robot program as `mft krl` writes it. */
export interface Krl {
  name: string;
  src: string;
  dat: string;
  /** Every file: main .src/.dat and one pair per module of a long program. */
  files: { name: string; text: string }[];
  /** x, y, z, a, b, c, t, v per pose. */
  csv: string;
  /** The path with its linked, timed toolpath (robot base frame). */
  pathJson: string;
  cycleTime: number;
  status: number;
  poses: number;
  warnings: string[];
}

/** What the page shows of a robot program (the worker keeps the big texts to itself). */
export interface KrlSummary {
  name: string;
  cycleTime: number;
  status: number;
  poses: number;
  warnings: string[];
}

/** `mft::mesh::LoadOptions` (missing fields take the library defaults). */
export interface LoadOptions {
  units?: "mm" | "m" | "in";
  weld_tolerance?: number;
  component?: number | null;
}

export type Capabilities = Record<"load" | "raster" | "curve" | "point" | "spiral" | "krl", boolean>;

export type Request =
  | { id: number; op: "init" }
  | { id: number; op: "display"; port: MessagePort }
  | {
      id: number;
      op: "load";
      blob: Blob;
      name: string;
      options: LoadOptions;
      displayTriangles?: number;
      display?: Display;
    }
  | { id: number; op: "plan"; kind: PathKind; params: Record<string, unknown> }
  | { id: number; op: "krl"; json: string; params: Record<string, unknown>; summary?: boolean }
  | { id: number; op: "pick"; origin: [number, number, number]; direction: [number, number, number] };

export type Reply =
  | { id: number; ok: true; value: unknown; ms: number }
  | { id: number; ok: false; error: string }
  | { id: number; progress: number; stage: string };

/** A part's display buffers on the port from the planning worker to the render worker. */
export interface DisplayMessage {
  key: number;
  mesh: MeshShape;
}

/** The path file (DESIGN.md, "The path file"), as far as the page reads it. */
export interface PathJson {
  format: "mft-path";
  version: number;
  units: string;
  kind: PathKind;
  mesh: { name: string; triangles: number };
  params: Record<string, unknown>;
  passes: {
    index: number;
    kind?: "regular" | "fill" | "closing";
    segments: { points: number[][]; normals: number[][]; faces: number[] }[];
  }[];
  toolpath?: { poses: { p: number[]; abc: number[]; t: number; v: number; kind: "scan" | "link" }[] };
  warnings?: unknown[];
}

// ---- the view: the page (view.ts) and the view server (view-server.ts), which runs
// in the render worker (render-worker.ts) or, without OffscreenCanvas, on
// the page. Both places speak these messages.

export type Vec3 = [number, number, number];

/** Edge colours by edge index, in the view and on the edge labels. */
export const EDGE_COLOURS = [0xd62728, 0x2ca02c, 0x1f77b4, 0x9467bd, 0xff7f0e, 0x17becf, 0x8c564b, 0xe377c2];

/** A click in the view: an edge within 8 px, else the camera ray through it. */
export type Hit = { edge: number } | { ray: { origin: Vec3; direction: Vec3 } };

/** What the view draws of the path's glyphs. */
export interface ShowFlags {
  normals: boolean;
  frames: boolean;
}

/** A pointer, wheel or key event of the page's canvas, as the render worker gets it
 *  (coordinates in CSS px relative to the canvas). */
export interface ForwardedEvent {
  type: string;
  pointerId?: number;
  pointerType?: string;
  isPrimary?: boolean;
  button?: number;
  buttons?: number;
  clientX?: number;
  clientY?: number;
  deltaX?: number;
  deltaY?: number;
  deltaZ?: number;
  deltaMode?: number;
  key?: string;
  ctrlKey?: boolean;
  shiftKey?: boolean;
  metaKey?: boolean;
  altKey?: boolean;
}

/** A path's summary for the page (exports.ts `pathInfo`). */
export interface PathInfo {
  kind: PathKind;
  stats: { passes: number; segments: number; points: number; length: number; cycleTime: number | null };
  warnings: { text: string; at?: Vec3 }[];
}

export interface ViewSize {
  width: number;
  height: number;
  dpr: number;
}

export type ViewRequest =
  /** Can this worker draw? (answered by a `probe` reply) */
  | { op: "probe" }
  /** An HTMLCanvasElement (main-thread view) is listened to directly; an
   *  OffscreenCanvas gets its events as `event` messages. */
  | ({ op: "init"; canvas: OffscreenCanvas | HTMLCanvasElement } & ViewSize)
  | { op: "port"; port: MessagePort }
  | ({ op: "resize" } & ViewSize)
  | { op: "event"; event: ForwardedEvent }
  | { op: "setMesh"; key: number }
  | { op: "setMesh"; mesh: MeshShape }
  | { op: "highlight"; edge: number | null; edgeB: number | null }
  | { op: "mark"; p: Vec3 | null; name: string; colour: number }
  /** Draws path `id` (0: none); a path the view has had (same `id`) is not
   *  sent again. `text` is the path JSON; with `ask` the view answers its PathInfo. */
  | { op: "setPath"; id: number; path?: PathJson; text?: string; show: ShowFlags; ask?: number }
  | { op: "focus"; p: Vec3 }
  | { op: "screenOf"; id: number; p: Vec3 }
  | { op: "pixels"; id: number; points: { x: number; y: number }[] }
  | { op: "info"; id: number }
  | { op: "destroy" };

export type ViewReply =
  | { type: "hit"; hit: Hit }
  /** Label positions, x and y per label in CSS px, after each frame. */
  | { type: "placed"; xy: number[] }
  | { type: "answer"; id: number; value: unknown }
  | { type: "probe"; ok: boolean; message?: string }
  | { type: "error"; id?: number; message: string };
