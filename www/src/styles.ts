// The element's CSS, scoped by its shadow root (nothing leaks to the host).
export const CSS = `
:host { display: block; position: relative; min-height: 420px; height: 100%;
  font: 14px/1.4 system-ui, -apple-system, "Segoe UI", Roboto, sans-serif; color: #1d2430;
  --accent: #0b63c4; --line: #d5dbe3; --bg: #ffffff; --muted: #5b6675; --bad: #b3261e; --warn: #8a5a00;
  container-type: inline-size; }
* { box-sizing: border-box; }
[hidden] { display: none !important; }
.app { display: grid; grid-template-columns: minmax(0, 1fr) 330px; grid-template-rows: auto minmax(0, 1fr);
  height: 100%; min-height: inherit; background: var(--bg); border: 1px solid var(--line); }
@container (max-width: 760px) {
  .app { grid-template-columns: minmax(0, 1fr); grid-template-rows: auto 55vh auto; height: auto; }
  .panel { border-left: 0 !important; border-top: 1px solid var(--line); max-height: none !important; }
}
header { grid-column: 1 / -1; display: flex; flex-wrap: wrap; gap: 8px; align-items: center; padding: 6px 10px;
  border-bottom: 1px solid var(--line); background: #f9fafb; }
header h1 { font-size: 15px; margin: 0 8px 0 0; font-weight: 650; letter-spacing: .2px; }
header .file { color: var(--muted); overflow: hidden; text-overflow: ellipsis; white-space: nowrap; max-width: 40ch; }
header .spacer { flex: 1; }
button, .button, select, input { font: inherit; }
button, .button { border: 1px solid var(--line); background: #fff; border-radius: 6px; padding: 4px 10px; cursor: pointer;
  color: inherit; display: inline-flex; align-items: center; gap: 6px; min-height: 30px; }
button:hover, .button:hover { border-color: #9fb0c4; }
button:focus-visible, .button:focus-within, select:focus-visible, input:focus-visible, summary:focus-visible {
  outline: 2px solid var(--accent); outline-offset: 1px; }
button.primary { background: var(--accent); border-color: var(--accent); color: #fff; font-weight: 600; }
button:disabled { opacity: .5; cursor: default; }
.button input[type=file] { position: absolute; width: 1px; height: 1px; opacity: 0; }
.view { position: relative; overflow: hidden; min-height: 300px; }
.view canvas { display: block; width: 100%; height: 100%; touch-action: none; }
.labels { position: absolute; inset: 0; pointer-events: none; overflow: hidden; }
.edge-label { position: absolute; left: 0; top: 0; background: #fff; border: 2px solid; border-radius: 10px;
  padding: 0 6px; font-size: 12px; font-weight: 600; white-space: nowrap; }
.edge-label.selected { background: #ffcc00; }
.modes { position: absolute; left: 8px; top: 8px; display: flex; gap: 4px; background: rgba(255,255,255,.9);
  border: 1px solid var(--line); border-radius: 8px; padding: 3px; }
.modes button { border: 0; min-height: 26px; }
.modes button[aria-pressed=true] { background: #e3eefb; color: var(--accent); font-weight: 600; }
.readout { position: absolute; left: 8px; bottom: 8px; background: rgba(255,255,255,.92); border: 1px solid var(--line);
  border-radius: 6px; padding: 2px 8px; font: 12px ui-monospace, monospace; }
.readout:empty { display: none; }
.plots svg { display: block; width: 100%; height: auto; margin: 4px 0; cursor: pointer; font-family: system-ui, sans-serif; }
.view.has-robot .readout { bottom: 80px; }
.timeline { position: absolute; left: 8px; right: 8px; bottom: 8px; display: grid; gap: 2px 8px; align-items: center;
  grid-template-columns: auto minmax(0, 1fr) auto auto; background: rgba(255,255,255,.92); border: 1px solid var(--line);
  border-radius: 8px; padding: 4px 8px; font-size: 12px; }
.timeline .play { min-height: 26px; min-width: 36px; justify-content: center; }
.timeline .scrub { width: 100%; }
.timeline .speed { width: auto; }
.timeline .clock { font: 12px ui-monospace, monospace; white-space: nowrap; }
.timeline .pose, .timeline .joints { grid-column: 1 / -1; font: 12px ui-monospace, monospace; white-space: nowrap;
  overflow: hidden; text-overflow: ellipsis; }
.drop { position: absolute; inset: 0; display: none; place-items: center; background: rgba(11,99,196,.12);
  border: 3px dashed var(--accent); font-size: 18px; font-weight: 600; color: var(--accent); }
.view.dragging .drop { display: grid; }
.empty { position: absolute; inset: 0; display: grid; place-items: center; color: var(--muted); pointer-events: none; text-align: center; }
.panel { border-left: 1px solid var(--line); overflow: auto; max-height: 100%; padding: 8px 12px 16px; background: #fcfcfd; }
section { border-bottom: 1px solid var(--line); padding: 8px 0; }
section:last-child { border-bottom: 0; }
h2 { font-size: 12px; text-transform: uppercase; letter-spacing: .6px; color: var(--muted); margin: 0 0 6px; }
.row { display: grid; grid-template-columns: 1fr 150px; gap: 6px; align-items: center; margin: 4px 0; }
.row label { font-size: 13px; }
.row .unit { color: var(--muted); font-size: 12px; flex: 0 0 42px; }
.field { display: flex; align-items: center; gap: 4px; }
.field input { width: 100%; min-width: 0; padding: 3px 6px; border: 1px solid var(--line); border-radius: 5px; text-align: right; }
.field input[aria-invalid=true] { border-color: var(--bad); background: #fff4f3; }
select { width: 100%; padding: 3px 6px; border: 1px solid var(--line); border-radius: 5px; background: #fff; }
.errors { color: var(--bad); font-size: 12.5px; margin: 4px 0; padding-left: 18px; }
.errors:empty { display: none; }
.actions { display: flex; gap: 6px; margin-top: 8px; flex-wrap: wrap; }
progress { width: 100%; height: 8px; margin-top: 6px; }
progress[hidden] { display: none; }
.stage { color: var(--muted); font-size: 12px; min-height: 1.4em; }
dl { display: grid; grid-template-columns: auto 1fr; gap: 2px 10px; margin: 0; font-size: 13px; }
dt { color: var(--muted); }
dd { margin: 0; text-align: right; font-variant-numeric: tabular-nums; }
.edges { display: flex; flex-wrap: wrap; gap: 4px; }
.edges button { min-height: 26px; padding: 2px 8px; font-size: 12.5px; }
.edges button[aria-pressed=true] { background: #ffcc00; border-color: #c9a100; font-weight: 600; }
ul.warnings { list-style: none; margin: 0; padding: 0; }
ul.warnings button { width: 100%; text-align: left; border-color: #f0d9a8; background: #fffaf0; color: var(--warn);
  margin: 2px 0; font-size: 12.5px; display: block; }
ul.warnings li.repair button { border-color: var(--line); background: #f6f8fa; color: var(--muted); }
.toggles label { display: flex; gap: 6px; align-items: center; font-size: 13px; margin: 2px 0; }
.message { position: absolute; right: 12px; bottom: 12px; max-width: min(520px, 90%); background: #fff; border: 1px solid var(--bad);
  border-left: 5px solid var(--bad); border-radius: 6px; padding: 8px 34px 8px 10px; box-shadow: 0 4px 16px rgba(0,0,0,.12); z-index: 5; }
.message.info { border-color: var(--accent); }
.message[hidden] { display: none; }
.message .close { position: absolute; right: 4px; top: 4px; min-height: 24px; padding: 0 6px; border: 0; }
.hint { color: var(--muted); font-size: 12px; }
.units-notice { margin-top: 6px; padding: 6px 8px; border: 1px solid #f0d9a8; background: #fffaf0; color: var(--warn); font-size: 12px; }
.units-notice button { margin-top: 4px; }
.robot .actions button { min-height: 28px; padding: 2px 9px; }
.robot dd.pose { font: 11.5px ui-monospace, monospace; text-align: left; white-space: normal; }
.robot .rb-tele { margin-top: 4px; }
.robot .rb-tele.stale { opacity: .5; }
.rb-conn[data-conn=open] { color: #1b7f3b; font-weight: 600; }
.rb-conn[data-conn=lost], .rb-conn[data-conn=failed] { color: var(--bad); font-weight: 600; }
.rb-lost, .rb-error { margin: 6px 0; padding: 6px 8px; border: 1px solid var(--bad); border-left: 5px solid var(--bad);
  border-radius: 6px; background: #fff4f3; color: var(--bad); font-size: 12.5px; }
.rb-lost button { margin-top: 4px; }
ul.rb-log { list-style: none; margin: 6px 0 0; padding: 0; font-size: 12px; color: var(--muted); }
ul.rb-log li.warn, ul.rb-log li.error { color: var(--warn); }
`;
