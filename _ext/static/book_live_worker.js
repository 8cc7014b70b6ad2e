// The live book's lean explorer runner (see _ext/book_live.py and book_live.js): Pyodide in a
// worker, no JupyterLab and no IPython. It boots Python from the site's own Pyodide
// (live/static/pyodide: pyodide.js, pyodide.asm.wasm, the site's pyodide-lock.json), loads only
// the packages an explorer needs (lean-runner.json: numpy, scipy, matplotlib, ipywidgets without
// its kernel dependencies, mechanics; sympy when an explorer imports it), runs the explorer
// cell with book_live_runner.py and answers the page's control changes with the new PNG.
// Nothing is fetched from anywhere but the site.
//
// One Python for the whole book: the pages start this file as a SharedWorker (one name, with an
// extended lifetime where the browser has it), so that Python, its packages and the imported
// `mechanics` outlive a page: the next page of the book (or another tab) connects to the same
// worker and only builds its explorer. Where SharedWorker is missing the page starts it as a
// dedicated Worker (one Python per page), and the same code serves that one page.
/* global loadPyodide, importScripts */
"use strict";

let py = null;           // the Pyodide instance, once booted
let runner = null;       // book_live_runner (a PyProxy of the module)
let lean = null;         // lean-runner.json
let booting = null;      // the promise of the boot, shared by every page that connects
let loaded = new Set();  // packages loaded so far
let queue = Promise.resolve();   // one Python job at a time, in the order the pages sent them
let current = null;      // the page whose job runs now (its explorer's stderr goes to it)
const pages = new Set(); // every connected page
const T0 = performance.now();

// A connected page: its port, its own clock and the phases of its start.
function Page(port) {
  this.port = port;
  this.t0 = performance.now();
  this.timings = [];
  this.keys = new Set();
}
Page.prototype.post = function (msg, transfer) { this.port.postMessage(msg, transfer || []); };
Page.prototype.mark = function (phase) {
  this.timings.push([phase, Math.round(performance.now() - this.t0) / 1000]);
};
function broadcast(msg) { pages.forEach((p) => p.post(msg)); }
function status(text, extra, page) {
  const msg = Object.assign({type: "status", text: text}, extra || {});
  if (page) page.post(msg); else broadcast(msg);
}
function markAll(phase) { pages.forEach((p) => p.mark(phase)); }

async function loadPackages(names) {
  const todo = names.filter((n) => !loaded.has(n));
  if (!todo.length) return;
  await py.loadPackage(todo, {messageCallback: () => {},
                              errorCallback: (m) => broadcast({type: "status", text: "", warning: m})});
  todo.forEach((n) => loaded.add(n));
}

async function boot(init) {
  const t0 = performance.now();
  lean = await (await fetch(init.indexURL + "lean-runner.json")).json();
  // The site's lockfile, with the lean dependencies of ipywidgets and mechanics (no IPython, and
  // sympy only on demand): the packages come from the same files and are checked against the
  // same sha256.
  const lock = await (await fetch(init.indexURL + "pyodide-lock.json")).json();
  for (const [name, depends] of Object.entries(lean.depends)) {
    if (lock.packages[name]) lock.packages[name].depends = depends;
  }
  const lockURL = URL.createObjectURL(new Blob([JSON.stringify(lock)], {type: "application/json"}));
  const extra = (init.extra || []).filter((n) => lock.packages[n] && !lean.packages.includes(n));
  const wanted = lean.packages.concat(extra);
  // The wheels download while Python boots (into the browser's HTTP cache, where Pyodide's own
  // requests then find them); the next pages read them from there.
  const prefetch = wanted.map((n) => fetch(init.indexURL + lock.packages[n].file_name)
    .then((r) => r.arrayBuffer()).catch(() => null));
  markAll("lock");
  importScripts(init.indexURL + "pyodide.js");
  status("starting Python", {phase: "python"});
  py = await loadPyodide({indexURL: init.indexURL, lockFileURL: lockURL, fullStdLib: false,
                          stdout: () => {},
                          stderr: (line) => (current ? current.post({type: "stderr", text: line})
                                                     : broadcast({type: "stderr", text: line}))});
  markAll("python");
  status("loading numpy, scipy, matplotlib", {phase: "packages"});
  await Promise.all(prefetch);
  markAll("downloaded");
  await loadPackages(wanted);
  markAll("packages");
  const source = await (await fetch(init.runnerURL)).text();
  py.FS.writeFile("/home/pyodide/book_live_runner.py", source);
  runner = py.pyimport("book_live_runner");
  runner.ipython_stub();
  markAll("runner");
  status("Python ready", {phase: "ready", seconds: (performance.now() - t0) / 1000});
}

function init(page, msg) {
  if (booting) {
    // Python is running, or starting, for another page: this page waits for the same boot.
    page.mark(py && runner ? "python already running" : "python starting for another page");
    return booting.then(() => {
      page.post({type: "status", text: "Python ready (already running in this browser)", phase: "ready",
                 seconds: 0, shared: true});
    });
  }
  booting = boot(msg);
  booting.catch(() => { booting = null; });   // a failed boot is tried again by the next page
  return booting;
}

function toJs(proxy) {
  const out = proxy.toJs({dict_converter: Object.fromEntries, create_pyproxies: false});
  proxy.destroy();
  return out;
}

function reply(page, type, id, result, seq) {
  const png = result.png instanceof Uint8Array && result.png.length ? result.png : null;
  result.png = png;
  page.post(Object.assign({type: type, id: id, seq: seq}, result), png ? [png.buffer] : []);
}

async function start(page, id, code, packages) {
  await booting;
  const more = (packages || []).filter((n) => !loaded.has(n));
  if (more.length) {
    status(`loading ${more.join(", ")}`, {phase: "packages", id: id}, page);
    await loadPackages(more);
    more.forEach((n) => page.post({type: "loaded", name: n}));
    page.mark("load " + more.join(" "));
  }
  status("building the explorer", {phase: "explorer", id: id}, page);
  page.keys.add(id);
  for (let attempt = 0; attempt < 4; attempt++) {
    const result = toJs(runner.start(id, code));
    const missing = result.missing;
    const pkg = missing && lean.imports[missing];
    if (!result.ok && pkg && !loaded.has(pkg)) {
      status(`loading ${pkg}`, {phase: "packages", id: id, extra: pkg}, page);
      await loadPackages([pkg]);
      page.mark("load " + pkg);
      page.post({type: "loaded", name: pkg});
      continue;   // run the cell again, now that its module is there
    }
    page.mark("explorer " + id);
    result.timings = page.timings.slice();
    reply(page, result.ok ? "ready" : "failed", id, result);
    return;
  }
}

function release(page, ids) {
  const keys = (ids || Array.from(page.keys)).filter((k) => page.keys.has(k));
  keys.forEach((k) => page.keys.delete(k));
  if (runner && keys.length) runner.release(keys);
  pages.delete(page);
}

function handle(page, msg) {
  if (msg.type === "init") return init(page, msg);
  if (msg.type === "start") return start(page, msg.id, msg.code, msg.packages);
  if (msg.type === "set") {
    const result = toJs(runner.set_value(msg.id, msg.name, msg.value));
    reply(page, "update", msg.id, result, msg.seq);
  }
  if (msg.type === "release") release(page, msg.ids);
  return null;
}

function connect(port) {
  const page = new Page(port);
  pages.add(page);
  page.timings.push(["worker age", Math.round(page.t0 - T0) / 1000]);   // 0 for the worker this page started
  port.onmessage = (event) => {
    const msg = event.data;
    // The release of a page that is going away runs at once, not behind the queue.
    if (msg.type === "release") { release(page, msg.ids); return; }
    queue = queue.then(() => { current = page; return handle(page, msg); }).catch((err) => {
      page.post({type: "error", id: msg.id, seq: msg.seq, during: msg.type,
                 text: String(err && err.message ? err.message : err).split("\n").slice(-2).join(" ").slice(0, 300)});
    }).finally(() => { current = null; });
  };
}

if (typeof SharedWorkerGlobalScope !== "undefined" && self instanceof SharedWorkerGlobalScope) {
  self.onconnect = (event) => connect(event.ports[0]);
} else {
  connect(self);   // a dedicated Worker: the worker's own global scope is the one page's port
}
