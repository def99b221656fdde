// The engine's dedicated module worker: loads the wasm of `worker/web` (pddl_art_web) and
// hands every message from the page to its WorkerSession. Messages that arrive while the
// wasm is still loading are queued and handled in order once it is ready.
import init, { WorkerSession } from './pddl_art_web.js';

const queue = [];
let session = null;

onmessage = (event) => {
  if (session) {
    session.handle(event.data);
  } else {
    queue.push(event.data);
  }
};

init().then(
  () => {
    // Models are reached through the proxy that served this worker (its /v1).
    session = new WorkerSession((message) => postMessage(message), self.location.origin);
    for (const text of queue.splice(0)) {
      session.handle(text);
    }
  },
  (error) => {
    // The page shows this (the worker's `error` event carries the message).
    setTimeout(() => {
      throw new Error(`the engine's wasm could not be loaded: ${error}`);
    });
  },
);
