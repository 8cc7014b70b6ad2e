// Build step of the live book (_ext/book_live.py): run Pyodide under Node.js to byte-compile the
// site's wheels with Pyodide's own Python (_ext/pyodide_repack.py) and to make matplotlib's font
// list, which Pyodide's matplotlib otherwise rebuilds in every new browser kernel.
//
//   node pyodide_repack.mjs CONFIG.json
//
// CONFIG: {"pyodide": dir holding pyodide.mjs and a pyodide-lock.json of the wheels in it,
//          "ext": the _ext folder, "fontlist": where to write matplotlib's font list (or null),
//          "jobs": [{"src", "dst", "keep_source", "extra"}], "result": where to write the summary}
// All paths are absolute host paths; the host file system is mounted at /host inside Pyodide.
import fs from "node:fs";
import path from "node:path";
import { pathToFileURL } from "node:url";

const config = JSON.parse(fs.readFileSync(process.argv[2], "utf8"));
const dir = config.pyodide.endsWith("/") ? config.pyodide : config.pyodide + "/";
const { loadPyodide } = await import(pathToFileURL(path.join(dir, "pyodide.mjs")).href);
const pyodide = await loadPyodide({ indexURL: dir, lockFileURL: dir + "pyodide-lock.json", packageBaseUrl: dir,
                                    stdout: () => {}, stderr: (s) => process.stderr.write(s + "\n") });
pyodide.FS.mkdirTree("/host");
pyodide.FS.mount(pyodide.FS.filesystems.NODEFS, { root: "/" }, "/host");
const host = (p) => (p === null || p === undefined ? null : "/host" + path.resolve(p));

if (config.fontlist) {
  await pyodide.loadPackage(["matplotlib"], { messageCallback: () => {} });
}
pyodide.globals.set("CONFIG", pyodide.toPy({
  ext: host(config.ext), fontlist: host(config.fontlist), result: host(config.result),
  jobs: config.jobs.map((j) => ({ src: host(j.src), dst: host(j.dst), keep_source: !!j.keep_source,
                                  extra: Object.fromEntries(Object.entries(j.extra || {}).map(([k, v]) => [k, host(v)])) })),
}));
pyodide.runPython(`
import json, logging, pathlib, shutil, sys
sys.path.insert(0, CONFIG["ext"])
import pyodide_repack
if CONFIG["fontlist"]:
    logging.getLogger("matplotlib.font_manager").setLevel(logging.ERROR)
    import matplotlib
    matplotlib.use("agg")
    from matplotlib import font_manager
    # Pyodide's matplotlib reads and writes its font list next to font_manager.py
    shutil.copyfile(pathlib.Path(font_manager.__file__).parent / "fontlist.json", CONFIG["fontlist"])
done = pyodide_repack.repack_files(CONFIG["jobs"])
pathlib.Path(CONFIG["result"]).write_text(json.dumps({"python": sys.version, "done": done}))
`);
