// The library bundle's first load, read from the built files: the entry and
// everything it reaches by static import, `new Worker(new URL(...))` or
// `new URL("...", import.meta.url)`; dynamic `import()`s are lazy. Sizes are
// gzipped at zlib's default level (6). `node www/scripts/first-load.mjs` prints them.
import { readFileSync, readdirSync, statSync } from "node:fs";
import { join, relative } from "node:path";
import { fileURLToPath, pathToFileURL } from "node:url";
import { gzipSync } from "node:zlib";
import { parseAst } from "vite";

const libDir = fileURLToPath(new URL("../dist/lib/", import.meta.url));
const entry = join(libDir, "mft-planner.js");
/** A path relative to www/dist/lib, with forward slashes. */
const rel = (f) => relative(libDir, f).split("\\").join("/");

/** Whether an AST node is `import.meta.url`. */
const isMetaUrl = (n) =>
  n?.type === "MemberExpression" && n.object.type === "MetaProperty" && n.property.name === "url";

/** A string the code spells out (a literal or a template without `${}`), else null. */
function literal(n) {
  if (n?.type === "Literal" && typeof n.value === "string") return n.value;
  if (n?.type === "TemplateLiteral" && n.expressions.length === 0) return n.quasis[0].value.cooked;
  return null;
}

/** The files a JS file refers to: `eager` (static imports, URLs beside the
 *  module) and `lazy` (dynamic imports), as absolute paths. */
function references(file) {
  const eager = [];
  const lazy = [];
  const at = (spec) => {
    if (/^(data|blob):/.test(spec)) return null;
    const url = new URL(spec, pathToFileURL(file));
    if (url.protocol !== "file:") throw new Error(`${file}: refers to ${spec}, outside the bundle`);
    return fileURLToPath(url);
  };
  const visit = (n) => {
    if (!n || typeof n.type !== "string") return;
    if (n.source && /^(Import|ExportNamed|ExportAll)Declaration$/.test(n.type)) eager.push(at(n.source.value));
    if (n.type === "ImportExpression") {
      const spec = literal(n.source);
      if (spec === null) throw new Error(`${file}: import() of a computed name, which cannot be followed`);
      lazy.push(at(spec));
    }
    if (n.type === "NewExpression" && n.callee.name === "URL" && isMetaUrl(n.arguments[1])) {
      const spec = literal(n.arguments[0]);
      if (spec !== null) eager.push(at(spec));
    }
    for (const v of Object.values(n)) {
      if (Array.isArray(v)) v.forEach(visit);
      else if (v && typeof v === "object") visit(v);
    }
  };
  visit(parseAst(readFileSync(file, "utf8")));
  return { eager: eager.filter(Boolean), lazy: lazy.filter(Boolean) };
}

/** Every file reached from `roots` by eager references (JS files are read for theirs). */
function reach(roots) {
  const seen = new Set();
  const lazy = new Set();
  const todo = [...roots];
  while (todo.length) {
    const f = todo.pop();
    if (seen.has(f)) continue;
    if (!statSync(f, { throwIfNoEntry: false })?.isFile()) throw new Error(`${f}: referred to, but not built`);
    seen.add(f);
    if (!f.endsWith(".js")) continue;
    const r = references(f);
    todo.push(...r.eager);
    r.lazy.forEach((l) => lazy.add(l));
  }
  return { files: seen, lazy };
}

const row = (f) => {
  const body = readFileSync(f);
  return { file: rel(f), bytes: body.length, gzip: gzipSync(body).length };
};

/** The first load of www/dist/lib/mft-planner.js: its files with their sizes
 *  and the total gzipped, the lazy chunks (dynamic imports and what only they
 *  reach), and built files reached by neither. Paths relative to www/dist/lib. */
export function firstLoad() {
  const first = reach([entry]);
  const later = reach([...first.lazy].filter((f) => !first.files.has(f)));
  const lazy = [...later.files].filter((f) => !first.files.has(f));
  const built = readdirSync(libDir, { recursive: true }).map((f) => join(libDir, f));
  const unreached = built.filter((f) => statSync(f).isFile() && !first.files.has(f) && !later.files.has(f));
  const files = [...first.files].sort().map(row);
  return {
    files,
    gzip: files.reduce((s, f) => s + f.gzip, 0),
    lazy: lazy.sort().map(row),
    unreached: unreached.map(rel),
  };
}

if (process.argv[1] === fileURLToPath(import.meta.url)) {
  const load = firstLoad();
  const line = (f) => `${f.file.padEnd(44)} ${String(f.bytes).padStart(10)} ${String(f.gzip).padStart(10)}`;
  console.log(
    `${"first load of www/dist/lib/mft-planner.js".padEnd(44)} ${"bytes".padStart(10)} ${"gzip".padStart(10)}`,
  );
  load.files.forEach((f) => console.log(line(f)));
  console.log(`${"total".padEnd(44)} ${"".padStart(10)} ${String(load.gzip).padStart(10)}`);
  load.lazy.forEach((f) => console.log(`${line(f)}  (lazy)`));
  load.unreached.forEach((f) => console.log(`${f}  (not referred to)`));
}
