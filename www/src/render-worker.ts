// The render worker: the three.js scene on the page's canvas, transferred
// as an OffscreenCanvas, so drawing (software GL included) and the part's
// display buffers stay off the page's thread, and orbiting stays live while
// the planning worker plans.
/// <reference lib="webworker" />
import { ViewServer } from "./view-server";
import type { ViewReply, ViewRequest } from "./protocol";

declare const self: DedicatedWorkerGlobalScope;

const server = new ViewServer((r: ViewReply) => self.postMessage(r));
self.onmessage = (ev: MessageEvent<ViewRequest>) => server.receive(ev.data);
