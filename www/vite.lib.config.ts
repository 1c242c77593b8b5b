// The library bundle for host pages: www/dist/lib/mft-planner.js, an ES
// module defining <mft-planner> and exporting mount(). Workers, wasm and the
// lazy fallback view are emitted beside it and found through import.meta.url.
//
// A plain (non-`lib`) build with the entry's exports kept: Vite's library
// mode inlines every asset (the wasm would travel as base64 in the worker)
// and leaves ES output unminified.
import { defineConfig } from "vite";
import { fileURLToPath } from "node:url";

const root = fileURLToPath(new URL(".", import.meta.url));

export default defineConfig({
  root,
  base: "./",
  publicDir: false,
  build: {
    outDir: "dist/lib",
    emptyOutDir: false,
    target: "es2022",
    chunkSizeWarningLimit: 1500,
    // No <link rel="modulepreload"> put into the host's document for the lazy fallback.
    modulePreload: false,
    rollupOptions: {
      input: fileURLToPath(new URL("./src/lib.ts", import.meta.url)),
      preserveEntrySignatures: "strict",
      output: { entryFileNames: "mft-planner.js" },
    },
  },
  worker: { format: "es" },
});
