// The parameters panel's fields: units, limits and validation, and the
// mapping to the planners' serde parameter structs (the same the CLI reads).
import type { PathKind } from "./protocol";

export interface Field {
  key: string;
  /** Name in the library's parameter struct. */
  wire: string;
  /** "plan": the planner's struct; "motion": speed, ramps and robot output. */
  group: "plan" | "motion";
  label: string;
  unit: string;
  min: number;
  max: number;
  /** Whether the minimum itself is allowed. */
  minInclusive: boolean;
  integer?: boolean;
  /** May be left blank: the library's default applies (and the key is left out). */
  optional?: boolean;
  value: number | null;
  kinds: PathKind[];
  help: string;
}

const ALL: PathKind[] = ["raster", "curve", "point", "spiral"];

const WALKED: PathKind[] = ["raster", "curve", "spiral"];

// One field a line, so that the fields read as a table:
// prettier-ignore
export const FIELDS: Field[] = [
  { key: "step", wire: "step", group: "plan", label: "Step", unit: "mm", min: 0, max: 1e5, minInclusive: false, value: 29.4, kinds: ["raster"], help: "Spacing S between passes, measured along the surface." },
  { key: "first_offset", wire: "first", group: "plan", label: "First offset (blank = S/2)", unit: "mm", min: 0, max: 1e5, minInclusive: false, value: null, optional: true, kinds: ["raster"], help: "Surface distance of the first pass from the reference edge; blank for half a step." },
  { key: "distance", wire: "distance", group: "plan", label: "Distance", unit: "mm", min: 0, max: 1e5, minInclusive: false, value: 50, kinds: ["curve"], help: "Surface distance of the curve from the reference edge." },
  { key: "d1", wire: "d1", group: "plan", label: "Distance from edge A", unit: "mm", min: 0, max: 1e5, minInclusive: false, value: 200, kinds: ["point"], help: "Surface distance from the reference edge (A)." },
  { key: "d2", wire: "d2", group: "plan", label: "Distance from edge B", unit: "mm", min: 0, max: 1e5, minInclusive: false, value: 200, kinds: ["point"], help: "Surface distance from the second edge (B)." },
  { key: "pitch", wire: "pitch", group: "plan", label: "Pitch", unit: "mm", min: 0, max: 1e5, minInclusive: false, value: 29.4, kinds: ["spiral"], help: "Distance between turns, measured along the surface." },
  { key: "start", wire: "start", group: "plan", label: "Start distance", unit: "mm", min: 0, max: 1e5, minInclusive: true, value: 0, kinds: ["spiral"], help: "Surface distance of the first point from the centre." },
  { key: "max_gap", wire: "max_gap", group: "plan", label: "Max point spacing", unit: "mm", min: 0, max: 1e4, minInclusive: false, value: 5, kinds: WALKED, help: "Longest chord between two path points." },
  { key: "tolerance", wire: "tolerance", group: "plan", label: "Chord tolerance", unit: "mm", min: 0, max: 100, minInclusive: false, value: 0.05, kinds: WALKED, help: "How far a chord may leave the mesh section." },
  { key: "standoff", wire: "standoff", group: "motion", label: "Standoff", unit: "mm", min: 0, max: 1e4, minInclusive: true, value: 35, kinds: ALL, help: "Tool centre point distance from the surface along the normal." },
  { key: "speed", wire: "speed", group: "motion", label: "Speed", unit: "mm/s", min: 0, max: 2000, minInclusive: false, value: 100, kinds: ALL, help: "Scan speed along the passes (KUKA $VEL.CP ≤ 2 m/s)." },
  { key: "acceleration", wire: "accel", group: "motion", label: "Acceleration", unit: "mm/s²", min: 0, max: 1e5, minInclusive: false, value: 500, kinds: ALL, help: "Path acceleration limit for the ramps ($ACC.CP)." },
  { key: "smooth_normals", wire: "smooth_normals", group: "motion", label: "Smooth tool axis over", unit: "mm", min: 0, max: 1e4, minInclusive: true, value: 0, kinds: ALL, help: "Average the tool axis along each scan over this length (0: each point's facet normal). Fewer zig-zags at the standoff, a shorter cycle." },
];

export interface UiParams {
  kind: PathKind;
  edge: number | null;
  edgeB: number | null;
  centre: [number, number, number] | null;
  /** Spiral around the barycentre of hole #n instead of the picked centre. */
  centreHole: number | null;
  values: Record<string, number | null>;
}

export function defaults(): UiParams {
  return {
    kind: "raster",
    edge: null,
    edgeB: null,
    centre: null,
    centreHole: null,
    values: Object.fromEntries(FIELDS.map((f) => [f.key, f.value])),
  };
}

/** One-line problem with a field's text, or null when it is fine. */
export function checkField(f: Field, text: string): string | null {
  if (text.trim() === "") return f.optional ? null : `${f.label}: enter a value`;
  const v = Number(text);
  if (!Number.isFinite(v)) return `${f.label}: "${text}" is not a number`;
  if (f.integer && !Number.isInteger(v)) return `${f.label}: must be a whole number`;
  if (f.minInclusive ? v < f.min : v <= f.min)
    return `${f.label}: must be ${f.minInclusive ? "at least" : "more than"} ${f.min}${f.unit ? " " + f.unit : ""}`;
  if (v > f.max) return `${f.label}: must be at most ${f.max}${f.unit ? " " + f.unit : ""}`;
  return null;
}

/** Problems that stop planning (missing picks), one line each. */
export function checkRequest(p: UiParams, edges: number): string[] {
  const out: string[] = [];
  if (p.kind !== "spiral") {
    if (p.edge === null) out.push("Reference edge: click an edge of the part (or choose one in the list)");
    else if (p.edge < 1 || p.edge > edges)
      out.push(`Reference edge: #${p.edge} does not exist (the part has ${edges})`);
  }
  if (p.kind === "point") {
    if (p.edgeB === null) out.push("Edge B: choose the second edge");
    else if (p.edgeB === p.edge) out.push("Edge B: must differ from the reference edge");
  }
  if (p.kind === "spiral" && p.centre === null && p.centreHole === null)
    out.push("Spiral centre: click the surface to place it, or choose a hole");
  for (const f of FIELDS) {
    if (!f.kinds.includes(p.kind)) continue;
    const v = p.values[f.key];
    const err = checkField(f, v === null || v === undefined ? "" : String(v));
    if (err) out.push(err);
  }
  return out;
}

/** The request as the planner's parameter struct reads it (JSON object). */
export function kernelParams(p: UiParams): Record<string, unknown> {
  const out: Record<string, unknown> = {};
  for (const f of FIELDS) {
    const v = p.values[f.key];
    if (f.group === "plan" && f.kinds.includes(p.kind) && v !== null && v !== undefined) out[f.wire] = v;
  }
  if (p.kind === "raster" || p.kind === "curve") out.edge = p.edge;
  if (p.kind === "point") Object.assign(out, { edge_a: p.edge, edge_b: p.edgeB });
  if (p.kind === "spiral") out.centre = p.centreHole !== null ? { hole: p.centreHole } : { point: p.centre };
  return out;
}

/** Speed, ramp and standoff options for linking and the robot program. */
export function motionParams(p: UiParams): Record<string, unknown> {
  const out: Record<string, unknown> = {};
  for (const f of FIELDS) if (f.group === "motion") out[f.wire] = p.values[f.key];
  return out;
}

/** The request of `mft krl`: `{ motion, krl }` (MotionParams, KrlOptions). */
export function krlRequest(p: UiParams, name: string): Record<string, unknown> {
  return { motion: motionParams(p), krl: { name } };
}
