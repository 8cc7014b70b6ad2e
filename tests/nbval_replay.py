"""nbval replays the book build's executed notebooks instead of executing them a second time.

CI runs the strict book build first (``jupyter-book build``, ``execute_notebooks: cache``), which
executes every notebook and stores the executed copy in its jupyter-cache
(``<rootdir>/_build/.jupyter_cache``), then ``pytest``, in which nbval (``--nbval-lax``) would
execute every notebook again.  This plugin (loaded by the root ``conftest.py``) swaps nbval's
collector of each notebook for :class:`ReplayIPyNbFile`, a subclass that, when the build's cache
holds a *trustworthy* record of the notebook, starts no kernel: each cell item takes the cell's
executed outputs from the record and compares them with the notebook's stored outputs by nbval's
own machinery (its cell options, sanitize patterns, ``coalesce_streams``, ``compare_outputs``,
the "Unrun reference cell has outputs" check; an error output in a cell not marked
``raises-exception``/``# NBVAL_RAISES_EXCEPTION`` fails the cell as execution would).

A record is trusted only if all of these hold, otherwise nbval executes the notebook as always:

* jupyter-cache matches it to the notebook (``match_cache_notebook``: the md5 of the code cells'
  sources and metadata and the notebook's kernelspec, as myst-nb stores and looks records up);
* it was created after the newest modification of the notebook file and of every file under
  ``mechanics/`` (the library the notebooks import; ``__pycache__`` folders, which hold only
  byte code and numba's compiled cache, are left out);
* every non-empty code cell of the record was executed (no cell skipped by the executor).

``NBVAL_REPLAY=0`` (or ``false``/``no``/``off``) in the environment switches the replay off;
``NBVAL_REPLAY_CACHE=path`` points it at another jupyter-cache folder.  The terminal summary says
how many notebooks were replayed and how many executed, and why each one was (with pytest-xdist
the workers send their counts to the controller).
"""

from __future__ import annotations

import copy
import dataclasses
import datetime as dt
import os
import pathlib

import nbformat
import pytest
from nbval.plugin import IPyNbCell, IPyNbFile, NbCellError, coalesce_streams

ENV_SWITCH = "NBVAL_REPLAY"
ENV_CACHE = "NBVAL_REPLAY_CACHE"
#: jupyter-book's default cache folder, relative to the book root (``_config.yml`` sets no
#: ``execute.cache``, so myst-nb uses ``<outdir>/../.jupyter_cache`` = ``_build/.jupyter_cache``).
DEFAULT_CACHE = pathlib.Path("_build", ".jupyter_cache")
#: The library the notebooks import, relative to the rootdir.
LIBRARY = "mechanics"
_DERIVED_DIRS = frozenset({"__pycache__"})
_OFF = frozenset({"0", "false", "no", "off"})


# ---------------------------------------------------------------------------------------------
# Deciding whether a notebook may be replayed
# ---------------------------------------------------------------------------------------------

@dataclasses.dataclass(frozen=True)
class Replay:
    """A trusted cache record of one notebook: its executed code cells, in order."""

    pk: int
    created: dt.datetime
    cells: tuple

    def describe(self) -> str:
        return f"record {self.pk} of {self.created:%Y-%m-%d %H:%M:%S} UTC"


def replay_enabled() -> bool:
    """False when ``NBVAL_REPLAY`` is 0, false, no or off."""
    return os.environ.get(ENV_SWITCH, "1").strip().lower() not in _OFF


def cache_path(rootpath: pathlib.Path) -> pathlib.Path:
    """The jupyter-cache folder: ``$NBVAL_REPLAY_CACHE`` or ``<rootdir>/_build/.jupyter_cache``."""
    override = os.environ.get(ENV_CACHE, "").strip()
    if override:
        return pathlib.Path(override).expanduser().absolute()
    return pathlib.Path(rootpath) / DEFAULT_CACHE


def newest_source(paths) -> tuple[float, pathlib.Path | None]:
    """Newest modification time (s since the epoch) of the files in ``paths`` (files or folders,
    folders walked recursively without their ``__pycache__``), and that file."""
    newest, which = float("-inf"), None
    for path in paths:
        path = pathlib.Path(path)
        if path.is_dir():
            files = []
            for folder, dirs, names in os.walk(path):
                dirs[:] = [d for d in dirs if d not in _DERIVED_DIRS]
                files.extend(pathlib.Path(folder, n) for n in names)
        elif path.exists():
            files = [path]
        else:
            continue
        for f in files:
            try:
                mtime = f.stat().st_mtime
            except OSError:  # removed while walking
                continue
            if mtime > newest:
                newest, which = mtime, f
    return newest, which


def _as_utc(created: dt.datetime) -> dt.datetime:
    # jupyter-cache writes datetime.now(timezone.utc) to SQLite, which hands it back naive.
    return created.replace(tzinfo=dt.timezone.utc) if created.tzinfo is None else created


def _read_cached_notebook(cache, record):
    # Read the record's notebook file directly: get_cache_bundle() would also write the record's
    # "accessed" time into the build's database (two xdist workers would race on it).
    locate = getattr(cache, "_get_notebook_path_cache", None)
    if locate is None:  # another jupyter-cache layout: the public (writing) API
        return cache.get_cache_bundle(record.pk).nb
    return nbformat.read(str(locate(record.hashkey, raise_on_missing=True)), as_version=4)


def find_replay(nb, nb_path, rootpath) -> tuple[Replay | None, str]:
    """The trusted record of notebook ``nb`` (read from ``nb_path``), or None and why not.

    Returns
    -------
    (Replay or None, str)
        The record and a description of it, or None and the reason nbval must execute.
    """
    if not replay_enabled():
        return None, f"replay switched off ({ENV_SWITCH}={os.environ.get(ENV_SWITCH)})"
    folder = cache_path(rootpath)
    if not (folder / "global.db").is_file():  # never let get_cache() create an empty cache
        return None, f"no jupyter-cache at {folder}"
    try:
        from jupyter_cache import get_cache

        cache = get_cache(str(folder))
        try:
            record = cache.match_cache_notebook(nb)
        except KeyError:
            return None, "no record of this code in the build's cache (edited since the build?)"
        cached = _read_cached_notebook(cache, record)
    except Exception as exc:  # an unreadable cache is no reason to fail: execute
        return None, f"jupyter-cache unreadable ({type(exc).__name__}: {exc})"

    created = _as_utc(record.created)
    rootpath = pathlib.Path(rootpath)
    newest, which = newest_source([nb_path, rootpath / LIBRARY])
    if created.timestamp() <= newest:
        try:
            shown = which.relative_to(rootpath)
        except ValueError:
            shown = which
        stamp = dt.datetime.fromtimestamp(newest, dt.timezone.utc)
        return None, (f"record {record.pk} ({created:%Y-%m-%d %H:%M:%S} UTC) is older than "
                      f"{shown} ({stamp:%Y-%m-%d %H:%M:%S} UTC)")

    ours = [c for c in nb.cells if c.cell_type == "code"]
    theirs = [c for c in cached.cells if c.cell_type == "code"]
    if len(ours) != len(theirs) or any(a.source != b.source for a, b in zip(ours, theirs)):
        return None, f"record {record.pk} holds other code cells than the notebook"
    unrun = [i for i, c in enumerate(theirs) if c.source.strip() and c.execution_count is None]
    if unrun:
        return None, f"record {record.pk} has unexecuted cells {unrun[:5]}"
    replay = Replay(pk=record.pk, created=created, cells=tuple(theirs))
    return replay, replay.describe()


# ---------------------------------------------------------------------------------------------
# nbval's collector and items, replaying
# ---------------------------------------------------------------------------------------------

class ReplayIPyNbFile(IPyNbFile):
    """nbval's notebook collector; replays the build's record when one is trusted.

    The decision is taken when the notebook's first item runs (``setup``), so that with
    pytest-xdist only the worker that runs the notebook reads the cache.
    """

    replay: Replay | None = None
    replay_reason = ""

    def collect(self):
        # nbval's own collection (cell options from tags and comments, their warnings) ...
        for item in super().collect():
            # ... with each item replaced by the replaying subclass (same name, same node id).
            yield ReplayIPyNbCell.from_parent(
                self, name=item.name, cell_num=item.cell_num, cell=item.cell, options=item.options)

    def setup(self):
        self.replay, self.replay_reason = find_replay(self.nb, self.path, self.config.rootpath)
        tally = self.config.stash[_TALLY]
        if self.replay is not None:
            tally.replayed[self.nodeid] = self.replay_reason
            self.setup_sanitize_files()  # no kernel
        else:
            tally.executed[self.nodeid] = self.replay_reason
            super().setup()


class ReplayIPyNbCell(IPyNbCell):
    """nbval's cell item; with a trusted record, the executed outputs come from the record."""

    def runtest(self):
        replay = self.parent.replay
        if replay is None:
            return super().runtest()
        # From here on nbval's IPyNbCell.runtest, with the kernel's messages replaced by the
        # record's outputs of this cell.
        if self.options["skip"]:
            pytest.skip()
        outs = [copy.deepcopy(out) for out in replay.cells[self.cell_num].get("outputs", [])]
        self.test_outputs = outs
        for out in outs:
            if out.output_type == "error" and not self.options["check_exception"]:
                self.raise_cell_error("Cell execution caused an exception",
                                      "\n" + "\n".join(out.get("traceback", [])))
        outs[:] = coalesce_streams(outs)

        unrun = self.cell.execution_count is None
        if unrun and self.cell.outputs:
            self.raise_cell_error("Unrun reference cell has outputs")
        if self.options["check"] and not unrun:
            if not self.compare_outputs(outs, coalesce_streams(self.cell.outputs)):
                self.raise_cell_error("Cell outputs differ", "\n".join(self.comparison_traceback))

    def repr_failure(self, excinfo):
        text = super().repr_failure(excinfo)
        replay = self.parent.replay
        if replay is not None and isinstance(excinfo.value, NbCellError):
            text += (f"\n(outputs replayed from the book build's jupyter-cache, {replay.describe()};"
                     f" {ENV_SWITCH}=0 executes the notebook instead)")
        return text


# ---------------------------------------------------------------------------------------------
# Hooks
# ---------------------------------------------------------------------------------------------

@dataclasses.dataclass
class _Tally:
    replayed: dict = dataclasses.field(default_factory=dict)   # node id -> record
    executed: dict = dataclasses.field(default_factory=dict)   # node id -> why not replayed


_TALLY = pytest.StashKey[_Tally]()


def _nbval_on(config) -> bool:
    return bool(config.getoption("nbval", False) or config.getoption("nbval_lax", False))


def pytest_configure(config):
    config.stash[_TALLY] = _Tally()


@pytest.hookimpl(wrapper=True)
def pytest_collect_file(file_path, parent):
    """Replace nbval's collector of a notebook by the replaying one (never add a second)."""
    result = yield
    return [ReplayIPyNbFile.from_parent(parent, path=file_path) if type(node) is IPyNbFile
            else node for node in result]


def pytest_report_header(config):
    if not _nbval_on(config):
        return None
    if not replay_enabled():
        return f"nbval replay: off ({ENV_SWITCH}=0), every notebook is executed"
    return f"nbval replay: from {cache_path(config.rootpath)} ({ENV_SWITCH}=0 executes every notebook)"


def pytest_sessionfinish(session):
    workeroutput = getattr(session.config, "workeroutput", None)
    if workeroutput is not None:  # an xdist worker: send the counts to the controller
        tally = session.config.stash[_TALLY]
        workeroutput["nbval_replay"] = {"replayed": tally.replayed, "executed": tally.executed}


@pytest.hookimpl(optionalhook=True)
def pytest_testnodedown(node, error):
    """xdist controller: add a finished worker's counts."""
    data = getattr(node, "workeroutput", {}).get("nbval_replay")
    if data:
        tally = node.config.stash[_TALLY]
        tally.replayed.update(data["replayed"])
        tally.executed.update(data["executed"])


def pytest_terminal_summary(terminalreporter, exitstatus, config):
    tally = config.stash[_TALLY]
    if not (tally.replayed or tally.executed):
        return
    tr = terminalreporter
    tr.write_sep("-", "nbval replay")
    tr.write_line(f"nbval replay: {len(tally.replayed)} notebook(s) replayed from the book build's "
                  f"jupyter-cache, {len(tally.executed)} executed")
    for nodeid, why in sorted(tally.executed.items()):
        tr.write_line(f"  executed  {nodeid}: {why}")
    for nodeid, what in sorted(tally.replayed.items()):
        tr.write_line(f"  replayed  {nodeid}: {what}")
