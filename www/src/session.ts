// The last session (mesh bytes, parameters, plan) kept in IndexedDB so a
// reload opens where the user left off. The mesh, the parameters and the
// plan are stored apart, so saving a parameter never copies the mesh bytes
// or a big plan again.
import type { UiParams } from "./params";

export interface Session {
  name: string;
  /** The mesh file as read (stored as a Blob: no copy on the page's thread). */
  blob: Blob;
  /** File units the mesh was read in ("mm", "m", "in"). */
  units?: string;
  params: UiParams | null;
  pathJson: string | null;
}

interface MeshRecord {
  name: string;
  blob: Blob;
  units?: string;
}

interface StateRecord {
  params: UiParams | null;
  pathJson: string | null;
}

/** The parameters record (older versions kept the plan in it too). */
interface ParamsRecord {
  params: UiParams | null;
  pathJson?: string | null;
}

const DB = "mft-planner";
const STORE = "session";

function open(): Promise<IDBDatabase> {
  return new Promise((resolve, reject) => {
    const req = indexedDB.open(DB, 1);
    req.onupgradeneeded = () => req.result.createObjectStore(STORE);
    req.onsuccess = () => resolve(req.result);
    req.onerror = () => reject(req.error ?? new Error("IndexedDB unavailable"));
  });
}

async function run<T>(mode: IDBTransactionMode, f: (s: IDBObjectStore) => IDBRequest<T>): Promise<T> {
  const db = await open();
  try {
    return await new Promise<T>((resolve, reject) => {
      const tx = db.transaction(STORE, mode);
      const req = f(tx.objectStore(STORE));
      tx.oncomplete = () => resolve(req.result);
      tx.onerror = () => reject(tx.error ?? new Error("IndexedDB transaction failed"));
    });
  } finally {
    db.close();
  }
}

export class SessionStore {
  private state: StateRecord = { params: null, pathJson: null };

  constructor(private readonly key: string) {}

  async load(): Promise<Session | null> {
    try {
      const mesh = await run("readonly", (st) => st.get(`${this.key}:mesh`) as IDBRequest<MeshRecord | undefined>);
      const state = await run("readonly", (st) => st.get(`${this.key}:state`) as IDBRequest<ParamsRecord | undefined>);
      const path = await run("readonly", (st) => st.get(`${this.key}:path`) as IDBRequest<string | null | undefined>);
      if (!mesh || !(mesh.blob instanceof Blob)) return null;
      this.state = { params: state?.params ?? null, pathJson: path !== undefined ? path : (state?.pathJson ?? null) };
      return { ...mesh, params: this.state.params, pathJson: this.state.pathJson };
    } catch {
      return null;
    }
  }

  /** A new mesh: its bytes, and the state reset to `params` with no plan. */
  async saveMesh(name: string, blob: Blob, units: string | undefined, params: UiParams): Promise<void> {
    await run("readwrite", (st) => st.put({ name, blob, units } satisfies MeshRecord, `${this.key}:mesh`)).catch(
      () => undefined,
    );
    await this.saveState({ params, pathJson: null });
  }

  /** Parameters and/or the plan; the mesh stays as stored, and the plan
   *  is written only when it is given. */
  async saveState(part: Partial<StateRecord>): Promise<void> {
    this.state = { ...this.state, ...part };
    const rec: ParamsRecord = { params: structuredClone(this.state.params) };
    const path = part.pathJson;
    await run("readwrite", (st) => {
      if (path !== undefined) st.put(path, `${this.key}:path`);
      return st.put(rec, `${this.key}:state`);
    }).catch(() => undefined);
  }
}
