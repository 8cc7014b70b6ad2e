// The live book (see _ext/book_live.py): a "Run this chapter live" link at the top of a chapter,
// and a "Run this explorer live" button on each explorer cell, which replaces the static figure,
// in place, with the working explorer: Python (Pyodide) in a Web Worker runs the cell
// (book_live_worker.js), and the page draws its sliders and shows the figure it renders.
// Everything is served by the site itself (live/): no server, no network.
(function () {
  "use strict";
  const cfg = window.BOOK_LIVE;
  if (!cfg) return;

  function button(text, title) {
    const b = document.createElement("button");
    b.type = "button";
    b.className = "book-live-button";
    b.textContent = text;
    b.title = title;
    return b;
  }

  function chapterBar() {
    const article = document.querySelector("article.bd-article") || document.querySelector("main");
    if (!article) return;
    const bar = document.createElement("div");
    bar.className = "book-live-bar book-live-chapter";
    const link = document.createElement("a");
    link.className = "book-live-button";
    link.href = cfg.root + "lab/index.html?path=" + encodeURIComponent(cfg.notebook);
    link.target = "_blank";
    link.rel = "noopener";
    link.textContent = "\u25B6 Run this chapter live";
    link.title = "Open this chapter in JupyterLab running in your browser (Python in WebAssembly, no server)";
    bar.appendChild(link);
    const note = document.createElement("span");
    note.className = "book-live-note";
    note.textContent = " in-browser JupyterLab; the first start downloads about 80 MB, then works offline";
    bar.appendChild(note);
    article.insertBefore(bar, article.firstChild);
  }

  // ------------------------------------------------------------------ the lean explorer runner
  // One worker (book_live_worker.js: Pyodide, no JupyterLab, no IPython), shared by the book's
  // pages, runs the page's explorers; the page draws their controls as HTML inputs and shows the
  // PNG it sends.
  const WARM_KEY = "book-live-runner";   // localStorage: a previous start here (assets cached)
  const SHARED_NAME = "book-live-python"; // the one Python of the book's pages (a SharedWorker)
  // This page's explorers are "<page>:<index>" in the worker, which serves every page of the book.
  const PAGE = Math.random().toString(36).slice(2, 10);
  const key = (i) => PAGE + ":" + i;
  let runner = null;

  function absolute(path) { return new URL(path, window.location.href).href; }

  function warmState() {
    try { return JSON.parse(window.localStorage.getItem(WARM_KEY) || "null"); } catch (e) { return null; }
  }
  function rememberWarm(extra) {
    try {
      const old = warmState() || {extra: []};
      const all = Array.from(new Set((old.extra || []).concat(extra || [])));
      window.localStorage.setItem(WARM_KEY, JSON.stringify({extra: all, time: Date.now()}));
    } catch (e) { /* private mode: no warm start in the background, the click still works */ }
  }

  function Runner(packages) {
    const warm = warmState();
    this.t0 = performance.now();
    this.phase = "starting Python";
    this.ready = false;
    this.waiting = {};        // id -> {resolve} of a start
    this.views = {};          // id -> the view that shows explorer id
    this.extra = [];
    this.stderr = [];
    this.lean = fetch(cfg.root + "static/pyodide/lean-runner.json").then((r) => r.json()).catch(() => null);
    // One Python for every page of the book: a SharedWorker (its lifetime extended past this page
    // where the browser allows, so that the next page finds Python running); a Worker of this
    // page's own where SharedWorker is missing.
    let worker = null;
    if (typeof SharedWorker !== "undefined") {
      try {
        worker = new SharedWorker(cfg.worker, {name: SHARED_NAME, extendedLifetime: true});
        this.port = worker.port;
        this.shared = true;
      } catch (e) { worker = null; }
    }
    if (!worker) {
      worker = new Worker(cfg.worker);
      this.port = worker;
      this.shared = false;
    }
    worker.onerror = (event) => this.fail("the Python worker could not start: " + (event.message || "error"));
    this.port.onmessage = (event) => this.receive(event.data);
    this.port.postMessage({type: "init", indexURL: absolute(cfg.root + "static/pyodide/"),
                           runnerURL: absolute(cfg.runner),
                           extra: (warm ? warm.extra : []).concat(packages || [])});
    // A page that is left for good gives its explorers back (a page kept in the back-forward
    // cache keeps them: it may come back with its sliders).
    window.addEventListener("pagehide", (event) => {
      if (!event.persisted) this.port.postMessage({type: "release"});
    });
  }
  Runner.prototype.receive = function (msg) {
    if (msg.type === "status") {
      if (msg.text) this.phase = msg.text;
      if (msg.phase === "ready") this.ready = true;
    } else if (msg.type === "loaded") {
      this.extra.push(msg.name);
    } else if (msg.type === "stderr") {
      this.stderr.push(msg.text);
      Object.values(this.views).forEach((v) => v.showStderr(this.stderr));
    } else if (msg.type === "ready" || msg.type === "failed") {
      const w = this.waiting[msg.id];
      delete this.waiting[msg.id];
      if (msg.type === "ready") rememberWarm(this.extra);
      if (w) w.resolve(msg);
    } else if (msg.type === "update") {
      const v = this.views[msg.id];
      if (v) v.updated(msg);
    } else if (msg.type === "error") {
      if (msg.during === "start" || msg.during === "init") {
        this.fail(msg.text);
      } else {
        const v = this.views[msg.id];
        if (v) v.updated({message: "<b>The explorer stopped:</b> " + escapeHtml(msg.text), png: null, failed: true});
      }
    }
  };
  Runner.prototype.fail = function (text) {
    this.failure = text;
    Object.keys(this.waiting).forEach((id) => {
      this.waiting[id].resolve({type: "failed", id: id, error: text});
      delete this.waiting[id];
    });
  };
  // Start explorer ``id`` (its cell's code); a promise of the worker's "ready" or "failed" message.
  Runner.prototype.start = function (id, code, packages) {
    if (this.failure) return Promise.resolve({type: "failed", id: id, error: this.failure});
    return new Promise((resolve) => {
      this.waiting[id] = {resolve: resolve};
      this.port.postMessage({type: "start", id: id, code: code, packages: packages || []});
    });
  };
  Runner.prototype.set = function (id, name, value, seq) {
    this.port.postMessage({type: "set", id: id, name: name, value: value, seq: seq});
  };
  function getRunner(packages) { if (!runner) runner = new Runner(packages); return runner; }

  function escapeHtml(text) {
    const d = document.createElement("div");
    d.textContent = text;
    return d.innerHTML;
  }
  function pngUrl(png) { return URL.createObjectURL(new Blob([png], {type: "image/png"})); }

  // The working explorer in the page: controls, message, figure; a control change goes to the
  // worker, the latest value wins while a render runs (the others are dropped).
  function View(cell, id, result, runner) {
    this.id = id;
    this.runner = runner;
    this.busy = false;
    this.pending = null;
    this.seq = 0;
    this.inputs = {};
    const root = document.createElement("div");
    root.className = "book-live-lean";
    root.dataset.bookLive = "explorer";
    this.controls = document.createElement("div");
    this.controls.className = "book-live-controls";
    this.message = document.createElement("div");
    this.message.className = "book-live-message";
    this.figure = document.createElement("img");
    this.figure.className = "book-live-figure";
    this.figure.alt = "the explorer's figure, recomputed in your browser";
    this.stderr = document.createElement("pre");
    this.stderr.className = "book-live-stderr";
    this.stderr.hidden = true;
    root.append(this.controls, this.message, this.figure, this.stderr);
    this.root = root;
    result.controls.forEach((c) => this.addControl(c));
    this.updated(result);
    runner.views[id] = this;
    this.showStderr(runner.stderr);
  }
  View.prototype.addControl = function (c) {
    const row = document.createElement("label");
    row.className = "book-live-control";
    const name = document.createElement("span");
    name.className = "book-live-label";
    name.textContent = c.label;
    const readout = document.createElement("output");
    readout.className = "book-live-readout";
    let input;
    if (c.kind === "select") {
      input = document.createElement("select");
      c.options.forEach((o, i) => { const op = document.createElement("option"); op.value = String(i); op.textContent = o; input.appendChild(op); });
    } else {
      input = document.createElement("input");
      if (c.kind === "checkbox") input.type = "checkbox";
      else if (c.kind === "range" || c.kind === "log") {
        input.type = "range";
        input.min = String(c.min);
        input.max = String(c.max);
        input.step = c.step ? String(c.step) : "any";
      } else input.type = c.kind === "number" ? "number" : "text";
    }
    input.className = "book-live-input";
    input.dataset.name = c.name;
    input.dataset.kind = c.kind;
    input.disabled = !!c.disabled;
    const send = () => {
      let value;
      if (c.kind === "checkbox") value = input.checked;
      else if (c.kind === "select") value = Number(input.value);
      else if (c.kind === "text") value = input.value;
      else value = Number(input.value);
      if (c.kind === "range") readout.textContent = c.integer ? String(value) : value.toPrecision(3);
      this.request(c.name, value);
    };
    input.addEventListener(c.kind === "range" || c.kind === "log" ? "input" : "change", send);
    row.append(name, input, readout);
    this.controls.appendChild(row);
    this.inputs[c.name] = {input: input, readout: readout, kind: c.kind};
  };
  View.prototype.syncControls = function (controls) {
    (controls || []).forEach((c) => {
      const e = this.inputs[c.name];
      if (!e) return;
      if (c.kind === "range" || c.kind === "log") {
        e.input.min = String(c.min); e.input.max = String(c.max);
        if (!(this.pending && c.name in this.pending)) e.input.value = String(c.value);
      } else if (c.kind === "checkbox") e.input.checked = !!c.value;
      else if (c.kind === "select") e.input.value = String(c.index);
      else e.input.value = String(c.value);
      e.input.disabled = !!c.disabled;
      e.readout.textContent = c.readout;
    });
  };
  View.prototype.request = function (name, value) {
    if (this.busy) {            // coalesce: only the latest value of each control is sent next
      this.pending = this.pending || {};
      this.pending[name] = value;
      return;
    }
    this.busy = true;
    this.seq += 1;
    this.root.dataset.busy = "1";
    this.runner.set(this.id, name, value, this.seq);
  };
  View.prototype.updated = function (msg) {
    if (msg.png) {
      const old = this.figure.src;
      this.figure.src = pngUrl(msg.png);
      if (old && old.startsWith("blob:")) setTimeout(() => URL.revokeObjectURL(old), 1000);
    }
    this.message.innerHTML = msg.message || "";
    this.root.dataset.failed = msg.failed || msg.ok === false ? "1" : "";
    this.busy = false;
    this.syncControls(msg.controls);
    if (this.pending) {
      const next = this.pending;
      this.pending = null;
      Object.entries(next).forEach(([n, v]) => this.request(n, v));
    } else {
      delete this.root.dataset.busy;
    }
  };
  View.prototype.showStderr = function (lines) {
    if (!lines.length) return;
    this.stderr.hidden = false;
    this.stderr.textContent = lines.slice(-20).join("\n");
  };

  function megabytes(bytes) { return Math.round(bytes / 1e6); }

  function explorerButtons() {
    const cells = Array.from(document.querySelectorAll(".book-live-explorer"));
    const starts = {};          // explorer index -> promise of the worker's answer (background or click)
    const warm = !!warmState() && typeof Worker !== "undefined";
    const packages = (i) => (cfg.explorer_packages || [])[i] || [];
    const begin = (i, background) => {
      if (!starts[i]) {
        starts[i] = getRunner(packages(i)).start(key(i), cfg.explorers[i], packages(i));
        cells[i].dataset.bookLivePrepared = background ? "started" : "";
        if (background) starts[i].then((msg) => { cells[i].dataset.bookLivePrepared = msg.type; });
      }
      return starts[i];
    };
    cells.forEach((cell, i) => {
      const code = cfg.explorers[i];
      if (!code) return;
      const bar = document.createElement("div");
      bar.className = "book-live-bar book-live-explorer-bar";
      const b = button("\u25B6 Run this explorer live",
                       "Replace the figure below by the working explorer (Python runs in your browser)");
      bar.appendChild(b);
      const note = document.createElement("span");
      note.className = "book-live-note";
      note.textContent = " the figure below becomes the explorer with its sliders";  // leading space: words stay apart in textContent
      bar.appendChild(note);
      const output = cell.querySelector(".cell_output");
      cell.insertBefore(bar, output || null);
      b.addEventListener("click", () => {
        b.disabled = true;
        cell.dataset.bookLive = "started";
        const t0 = performance.now();
        const r = getRunner(packages(i));
        const first = !warm;
        let cost = "";
        r.lean.then((lean) => {
          if (lean && first) cost = ` (a first start downloads about ${megabytes(lean.download_bytes)} MB, ` +
                                    "kept by your browser for the next pages)";
        });
        const tick = () => {
          const s = Math.round((performance.now() - t0) / 1000);
          note.textContent = `starting Python in your browser, ${s} s: ${r.phase}\u2026${cost}`;
        };
        tick();
        const timer = setInterval(tick, 500);
        begin(i).then((msg) => {
          clearInterval(timer);
          const seconds = (performance.now() - t0) / 1000;
          if (msg.type !== "ready") {
            note.textContent = "the explorer could not start: " + (msg.error || "unknown error") +
                               " (the figure below is the book's default)";
            cell.dataset.bookLive = "failed";
            return;
          }
          const view = new View(cell, key(i), msg, r);
          if (output) {
            output.style.display = "none";
            output.insertAdjacentElement("afterend", view.root);
          } else {
            cell.appendChild(view.root);
          }
          note.textContent = `running in your browser (started in ${seconds.toFixed(1)} s): move a slider ` +
                             "to recompute the figure";
          cell.dataset.bookLive = "ready";
          cell.dataset.bookLiveSeconds = seconds.toFixed(2);
          cell.dataset.bookLiveTimings = JSON.stringify(msg.timings || []);
        });
      }, {once: true});
    });
    // A visit whose assets are in the browser's cache (a start on an earlier page): start Python
    // and build the explorer in the background once it scrolls into view, so that a click shows it
    // at once. A first visit downloads nothing until the reader clicks.
    // One background start at a time, and none once the reader has started an explorer (its
    // slider moves must not wait behind another explorer's start in the one Python).
    if (warm && "IntersectionObserver" in window) {
      const near = new Set();
      let busy = false;
      const next = () => {
        if (busy || cells.some((c) => c.dataset.bookLive)) return;
        const i = cells.findIndex((c, k) => near.has(k) && !starts[k] && cfg.explorers[k]);
        if (i < 0) return;
        busy = true;
        begin(i, true).then(() => { busy = false; next(); });
      };
      const seen = new IntersectionObserver((entries) => {
        entries.forEach((e) => {
          const i = cells.indexOf(e.target);
          if (e.isIntersecting) near.add(i); else near.delete(i);
        });
        next();
      }, {rootMargin: "100% 0px"});     // within a screen of the window
      cells.forEach((c) => seen.observe(c));
    }
  }

  function init() { chapterBar(); explorerButtons(); }
  if (document.readyState === "loading") document.addEventListener("DOMContentLoaded", init);
  else init();
})();
