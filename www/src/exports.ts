// Path statistics, CSV of the path points, and file downloads.
import type { PathInfo, PathJson, Vec3 } from "./protocol";

/** `length`: along the passes, mm; `cycleTime`: from the linked toolpath, s
 *  (null when the path is not timed). */
export type Stats = PathInfo["stats"];

function dist(a: number[], b: number[]): number {
  return Math.hypot((a[0] ?? 0) - (b[0] ?? 0), (a[1] ?? 0) - (b[1] ?? 0), (a[2] ?? 0) - (b[2] ?? 0));
}

export function stats(path: PathJson): Stats {
  let segments = 0;
  let points = 0;
  let length = 0;
  for (const pass of path.passes)
    for (const seg of pass.segments) {
      segments++;
      points += seg.points.length;
      for (let i = 1; i < seg.points.length; i++) length += dist(seg.points[i - 1]!, seg.points[i]!);
    }
  const poses = path.toolpath?.poses;
  const cycleTime = poses && poses.length > 0 ? poses[poses.length - 1]!.t - poses[0]!.t : null;
  return { passes: path.passes.length, segments, points, length, cycleTime };
}

/** What the page shows of a path: worked out where the path is parsed
 *  (the view), so the page's thread need not parse a big path. */
export function pathInfo(path: PathJson): PathInfo {
  return { kind: path.kind, stats: stats(path), warnings: (path.warnings ?? []).map((w) => pathWarning(w, path)) };
}

/** A path warning as text and, when it names a pass or point, where it is. */
function pathWarning(w: unknown, path: PathJson): { text: string; at?: Vec3 } {
  if (typeof w === "string") {
    const m = /pass (\d+)/i.exec(w);
    const pass = m ? path.passes.find((p) => p.index === Number(m[1])) : undefined;
    const pt = pass?.segments[0]?.points[0];
    return { text: w, at: pt as Vec3 | undefined };
  }
  const o = (w ?? {}) as { message?: string; point?: Vec3; pass?: number };
  const pass = o.pass !== undefined ? path.passes.find((p) => p.index === o.pass) : undefined;
  const at = o.point ?? (pass?.segments[0]?.points[0] as Vec3 | undefined);
  return { text: o.message ?? JSON.stringify(w), at };
}

/** One line a path point: pass, segment, index, position, normal, face. */
export function toCsv(path: PathJson): string {
  const lines = ["pass,segment,point,x_mm,y_mm,z_mm,nx,ny,nz,face"];
  for (const pass of path.passes)
    pass.segments.forEach((seg, s) =>
      seg.points.forEach((p, i) => {
        const n = seg.normals[i] ?? [];
        lines.push([pass.index, s, i, ...p, ...n, seg.faces[i]].join(","));
      }),
    );
  return lines.join("\n") + "\n";
}

export function download(parent: Node, name: string, text: string, type = "text/plain"): void {
  const url = URL.createObjectURL(new Blob([text], { type }));
  const a = document.createElement("a");
  a.href = url;
  a.download = name;
  a.style.display = "none";
  parent.appendChild(a);
  a.click();
  a.remove();
  setTimeout(() => URL.revokeObjectURL(url), 1000);
}

/** A KRL-safe program name from a file name: letters, digits, `_`, a
 *  letter first, at most 20 characters (modules add `_01`). */
export function baseName(name: string): string {
  const n = name.replace(/\.[^.]*$/, "").replace(/[^A-Za-z0-9_]/g, "_") || "path";
  return (/^[A-Za-z]/.test(n) ? n : "P_" + n).slice(0, 20);
}
