// The live book's lean explorer runner (see _ext/book_live.py and book_live.js): Pyodide in a
// Web Worker, no JupyterLab and no IPython. It boots Python from the site's own Pyodide
// (live/static/pyodide: pyodide.js, pyodide.asm.wasm, the site's pyodide-lock.json), loads only
// the packages an explorer needs (lean-runner.json: numpy, scipy, matplotlib, ipywidgets without
// its kernel dependencies, mechanics; sympy when an explorer imports it), runs the explorer
// cell with book_live_runner.py and answers the page's control changes with the new PNG.
// Nothing is fetched from anywhere but the site.
/* global loadPyodide, importScripts */
"use strict";

let py = null;           // the Pyodide instance, once booted
let runner = null;       // book_live_runner (a PyProxy of the module)
let lean = null;         // lean-runner.json
let loaded = new Set();  // packages loaded so far
let queue = Promise.resolve();   // one Python job at a time, in the order the page sent them

function post(msg, transfer) { self.postMessage(msg, transfer || []); }
function status(text, extra) { post(Object.assign({type: "status", text: text}, extra || {})); }
const T0 = performance.now();
const timings = [];      // [phase, seconds since the worker started], posted with every answer
function mark(phase) { timings.push([phase, Math.round(performance.now() - T0) / 1000]); }

async function loadPackages(names) {
  const todo = names.filter((n) => !loaded.has(n));
  if (!todo.length) return;
  await py.loadPackage(todo, {messageCallback: () => {}, errorCallback: (m) => status("", {warning: m})});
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
  mark("lock");
  importScripts(init.indexURL + "pyodide.js");
  status("starting Python", {phase: "python"});
  py = await loadPyodide({indexURL: init.indexURL, lockFileURL: lockURL, fullStdLib: false,
                          stdout: () => {}, stderr: (line) => post({type: "stderr", text: line})});
  mark("python");
  status("loading numpy, scipy, matplotlib", {phase: "packages"});
  await Promise.all(prefetch);
  mark("downloaded");
  await loadPackages(wanted);
  mark("packages");
  const source = await (await fetch(init.runnerURL)).text();
  py.FS.writeFile("/home/pyodide/book_live_runner.py", source);
  runner = py.pyimport("book_live_runner");
  runner.ipython_stub();
  mark("runner");
  status("Python ready", {phase: "ready", seconds: (performance.now() - t0) / 1000});
}

function toJs(proxy) {
  const out = proxy.toJs({dict_converter: Object.fromEntries, create_pyproxies: false});
  proxy.destroy();
  return out;
}

function reply(type, id, result, seq) {
  const png = result.png instanceof Uint8Array && result.png.length ? result.png : null;
  result.png = png;
  post(Object.assign({type: type, id: id, seq: seq}, result), png ? [png.buffer] : []);
}

async function start(id, code, packages) {
  const more = (packages || []).filter((n) => !loaded.has(n));
  if (more.length) {
    status(`loading ${more.join(", ")}`, {phase: "packages", id: id});
    await loadPackages(more);
    more.forEach((n) => post({type: "loaded", name: n}));
    mark("load " + more.join(" "));
  }
  status("building the explorer", {phase: "explorer", id: id});
  for (let attempt = 0; attempt < 4; attempt++) {
    const result = toJs(runner.start(id, code));
    const missing = result.missing;
    const pkg = missing && lean.imports[missing];
    if (!result.ok && pkg && !loaded.has(pkg)) {
      status(`loading ${pkg}`, {phase: "packages", id: id, extra: pkg});
      await loadPackages([pkg]);
      mark("load " + pkg);
      post({type: "loaded", name: pkg});
      continue;   // run the cell again, now that its module is there
    }
    mark("explorer " + id);
    result.timings = timings.slice();
    reply(result.ok ? "ready" : "failed", id, result);
    return;
  }
}

function handle(msg) {
  if (msg.type === "init") return boot(msg);
  if (msg.type === "start") return start(msg.id, msg.code, msg.packages);
  if (msg.type === "set") {
    const result = toJs(runner.set_value(msg.id, msg.name, msg.value));
    reply("update", msg.id, result, msg.seq);
  }
  return null;
}

self.onmessage = (event) => {
  const msg = event.data;
  queue = queue.then(() => handle(msg)).catch((err) => {
    post({type: "error", id: msg.id, seq: msg.seq, during: msg.type,
          text: String(err && err.message ? err.message : err).split("\n").slice(-2).join(" ").slice(0, 300)});
  });
};
