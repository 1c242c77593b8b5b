// The robot in the view (three.js, in the render worker or the page's
// fallback view): the arm's cylinders on its link frames, the floor grid,
// the reach envelope, and the TCP's trace, all placed by the library's
// RobotView (src/view/robot.rs). Moving it to a path time interpolates the
// library's per-pose link frames; no kinematics here.
import * as THREE from "three";
import type { RobotView } from "../pkg/mft";
import type { PlotData, RobotState } from "./protocol";

/** Points a plotted line keeps: the lowest and highest value in each of this many time slices. */
const PLOT_SLICES = 300;

/** Value `offset` of each `stride`-number row of `values` over `times`, thinned to each slice's lowest and highest. */
function thin(times: Float64Array, values: Float64Array, stride: number, offset: number): number[] {
  const n = times.length;
  const out: number[] = [];
  if (n === 0) return out;
  const start = times[0]!;
  const span = times[n - 1]! - start || 1;
  let slice = -1;
  let lo = { t: 0, v: 0 };
  let hi = { t: 0, v: 0 };
  const flush = () => {
    if (slice < 0) return;
    const [a, b] = lo.t <= hi.t ? [lo, hi] : [hi, lo];
    out.push(a.t, a.v);
    if (b !== a) out.push(b.t, b.v);
  };
  for (let i = 0; i < n; i++) {
    const t = times[i]!;
    const v = values[i * stride + offset]!;
    const s = Math.min(PLOT_SLICES - 1, Math.floor(((t - start) / span) * PLOT_SLICES));
    if (s !== slice) {
      flush();
      slice = s;
      lo = { t, v };
      hi = lo;
    } else if (v < lo.v) lo = { t, v };
    else if (v > hi.v) hi = { t, v };
  }
  flush();
  return out;
}

/** The plots of a robot program: joints within their limits, and TCP speed. */
export function plotData(r: RobotView): PlotData {
  return {
    end: r.times[r.times.length - 1] ?? 0,
    joints: [0, 1, 2, 3, 4, 5].map((k) => thin(r.times, r.joints, 6, k)),
    limits: r.limits.map(([lo, hi]): [number, number] => [lo, hi]),
    speed: thin(r.times, r.speeds, 1, 0),
    set: r.speed,
  };
}

/** Link colours: the fixed base, then links 1..6. */
const LINK_COLOURS = [0x4a4f57, 0xf07d00, 0xf07d00, 0xf07d00, 0xf07d00, 0xf07d00, 0x6b7078];

/** Numbers a pose's link frames take (6 frames of x, y, z, qx, qy, qz, qw). */
const FRAME = 7;
const LINKS = 6;

/** The index i with times[i] <= t < times[i + 1] (t clamped to the program), and the fraction to i + 1. */
function bracket(times: Float64Array, t: number): { i: number; f: number } {
  const n = times.length;
  if (n === 0 || t <= times[0]!) return { i: 0, f: 0 };
  if (t >= times[n - 1]!) return { i: n - 1, f: 0 };
  let lo = 0;
  let hi = n - 1;
  while (hi - lo > 1) {
    const mid = (lo + hi) >> 1;
    if (times[mid]! <= t) lo = mid;
    else hi = mid;
  }
  const dt = times[hi]! - times[lo]!;
  return { i: lo, f: dt > 0 ? (t - times[lo]!) / dt : 0 };
}

/** The state at t: joints and TCP position linear between poses, angles the short way round. */
export function robotState(r: RobotView, t: number): RobotState {
  const { i, f } = bracket(r.times, t);
  const n = r.times.length;
  const j = Math.min(i + 1, n - 1);
  const lerp = (a: Float64Array, k: number, angle: boolean) => {
    const x = a[6 * i + k]!;
    if (f === 0) return x;
    let d = a[6 * j + k]! - x;
    if (angle) d = ((((d + 180) % 360) + 360) % 360) - 180;
    return x + d * f;
  };
  const range = [0, 1, 2, 3, 4, 5];
  return {
    t: Math.min(Math.max(t, r.times[0] ?? 0), r.times[n - 1] ?? 0),
    pose: i,
    joints: range.map((k) => lerp(r.joints, k, false)),
    tcp: range.map((k) => lerp(r.tcp, k, k >= 3)),
  };
}

/** A cylinder from `a` to `b`. */
function cylinder(a: THREE.Vector3, b: THREE.Vector3, radius: number, material: THREE.Material): THREE.Mesh {
  const axis = new THREE.Vector3().subVectors(b, a);
  const m = new THREE.Mesh(new THREE.CylinderGeometry(radius, radius, Math.max(axis.length(), 1e-3), 20), material);
  m.position.addVectors(a, b).multiplyScalar(0.5);
  if (axis.lengthSq() > 0) m.quaternion.setFromUnitVectors(new THREE.Vector3(0, 1, 0), axis.normalize());
  return m;
}

/** The robot drawn from a RobotView, placed in the part's frame. */
export class RobotModel {
  readonly group = new THREE.Group();
  private links: THREE.Group[] = [];
  private trace: THREE.Line;
  private envelope: THREE.Mesh;
  private q = [new THREE.Quaternion(), new THREE.Quaternion()];

  constructor(readonly view: RobotView) {
    const b = view.baseInPart;
    this.group.position.set(b[0], b[1], b[2]);
    this.group.quaternion.set(b[3], b[4], b[5], b[6]);
    const materials = LINK_COLOURS.map(
      (color) => new THREE.MeshStandardMaterial({ color, roughness: 0.55, metalness: 0.1 }),
    );
    for (let k = 0; k <= LINKS; k++) {
      const g = new THREE.Group();
      g.name = `link-${k}`;
      this.links.push(g);
      this.group.add(g);
    }
    for (const s of view.solids) {
      const link = this.links[s.link];
      if (!link) continue;
      link.add(
        cylinder(
          new THREE.Vector3(...s.from),
          new THREE.Vector3(...s.to),
          s.radius,
          materials[s.link] ?? materials[0]!,
        ),
      );
    }
    const reach = view.reach.reduce((m, [r]) => Math.max(m, r), 0);
    const size = Math.ceil((2.4 * reach) / 500) * 500;
    const grid = new THREE.GridHelper(size, size / 250, 0x9aa5b1, 0xd0d6dd);
    grid.rotation.x = Math.PI / 2;
    grid.position.z = view.floor;
    this.group.add(grid);
    const profile = view.reach.map(([r, z]) => new THREE.Vector2(r, z));
    this.envelope = new THREE.Mesh(
      new THREE.LatheGeometry(profile, 64),
      new THREE.MeshBasicMaterial({
        color: 0x2e7dd7,
        transparent: true,
        opacity: 0.12,
        depthWrite: false,
        side: THREE.DoubleSide,
      }),
    );
    // The lathe turns about its y: the robot's A1 is z.
    this.envelope.rotation.x = Math.PI / 2;
    this.envelope.visible = false;
    this.group.add(this.envelope);
    const n = view.times.length;
    const points = new Float32Array(3 * n);
    for (let i = 0; i < n; i++) for (let c = 0; c < 3; c++) points[3 * i + c] = view.tcp[6 * i + c]!;
    const tg = new THREE.BufferGeometry().setAttribute("position", new THREE.BufferAttribute(points, 3));
    this.trace = new THREE.Line(tg, new THREE.LineBasicMaterial({ color: 0xc2185b }));
    this.trace.renderOrder = 4;
    this.group.add(this.trace);
    this.setTime(view.times[0] ?? 0);
  }

  /** The robot's state at path time t, the arm moved there and its trace drawn up to it. */
  setTime(t: number): RobotState {
    const r = this.view;
    const { i, f } = bracket(r.times, t);
    const j = Math.min(i + 1, r.times.length - 1);
    const L = r.links;
    for (let k = 0; k < LINKS; k++) {
      const g = this.links[k + 1]!;
      const a = (i * LINKS + k) * FRAME;
      const b = (j * LINKS + k) * FRAME;
      g.position.set(
        L[a]! + (L[b]! - L[a]!) * f,
        L[a + 1]! + (L[b + 1]! - L[a + 1]!) * f,
        L[a + 2]! + (L[b + 2]! - L[a + 2]!) * f,
      );
      this.q[0]!.set(L[a + 3]!, L[a + 4]!, L[a + 5]!, L[a + 6]!);
      this.q[1]!.set(L[b + 3]!, L[b + 4]!, L[b + 5]!, L[b + 6]!);
      g.quaternion.slerpQuaternions(this.q[0]!, this.q[1]!, f);
    }
    this.trace.geometry.setDrawRange(0, i + 1);
    return robotState(r, t);
  }

  showReach(on: boolean): void {
    this.envelope.visible = on;
  }

  /** The drawn robot's box in the part's frame (floor grid and envelope left out). */
  box(): THREE.Box3 {
    const box = new THREE.Box3();
    this.group.updateMatrixWorld(true);
    for (const l of this.links) box.expandByObject(l);
    return box;
  }

  dispose(): void {
    this.group.traverse((x) => (x as THREE.Mesh).geometry?.dispose());
  }
}
