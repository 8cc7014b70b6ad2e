// The live book (see _ext/book_live.py): a "Run this chapter live" link at the top of a chapter,
// and a "Run this explorer live" button on each explorer cell, which replaces the static figure,
// in place, with the working explorer in an embedded JupyterLite REPL. Everything it opens is
// served by the site itself (live/): Python runs in the browser (Pyodide), no server, no network.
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

  function explorerUrl(code) {
    const q = new URLSearchParams({kernel: "python", toolbar: "0", showBanner: "0", code: code});
    return cfg.root + "repl/index.html?" + q.toString();
  }

  function explorerButtons() {
    const cells = document.querySelectorAll(".book-live-explorer");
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
        const frame = document.createElement("iframe");
        frame.className = "book-live-frame";
        frame.title = "Live explorer";
        frame.src = explorerUrl(code);
        frame.dataset.bookLive = "explorer";
        if (output) {
          output.style.display = "none";
          output.insertAdjacentElement("afterend", frame);
        } else {
          cell.appendChild(frame);
        }
        note.textContent = "starting Python in your browser\u2026 (the first start downloads about 77 MB)";
        b.disabled = true;
        cell.dataset.bookLive = "started";
        watch(frame, note, cell, performance.now());
      }, {once: true});
    });
  }

  // The note beside the button follows the explorer in the frame (same origin): ready, or stopped.
  const READY = ".jp-OutputArea-output .widget-image, .jp-OutputArea-output .jupyter-widgets img";
  const FAILED = '.jp-OutputArea-output[data-mime-type="application/vnd.jupyter.error"]';
  function watch(frame, note, cell, t0) {
    const timer = setInterval(() => {
      let doc = null;
      try { doc = frame.contentDocument; } catch (e) { doc = null; }
      if (!doc) return;
      const seconds = Math.round((performance.now() - t0) / 1000);
      if (doc.querySelector(FAILED)) {
        clearInterval(timer);
        note.textContent = "the explorer stopped with an error (shown below)";
        cell.dataset.bookLive = "failed";
      } else if (doc.querySelector(READY)) {
        clearInterval(timer);
        note.textContent = `running in your browser (started in ${seconds} s): move a slider to recompute the figure`;
        cell.dataset.bookLive = "ready";
      } else if (seconds > 600) {
        clearInterval(timer);
      }
    }, 500);
  }

  function init() { chapterBar(); explorerButtons(); }
  if (document.readyState === "loading") document.addEventListener("DOMContentLoaded", init);
  else init();
})();
