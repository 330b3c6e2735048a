"""Running a sweep on ``dask.distributed``: a LocalCluster by default, any scheduler to scale out.

Output folder ``DIR``::

    DIR/sweep.json        the validated sweep, the resolved base scenario, the run count
    DIR/bags/<hash16>/    one rosbag2/MCAP bag per run, named by its scenario's content hash
    DIR/journal.jsonl     one line per finished run (what resuming reads)
    DIR/manifest.csv      one row per planned run (see vbi_ros.sweep.manifest)
    DIR/.sweep-token      random id: workers check they see the same DIR (shared filesystem)
    DIR/.locks/<hash16>   per-bag lock files (a bag is written by one task at a time)

A run is complete when its bag directory holds ``metadata.yaml`` (written only when the bag
is closed) and the bag is the run's scenario (journal entry with the same full hash, or the
scenario stored in the bag hashes to it). Complete runs are skipped; an incomplete bag left
by a kill is removed and rerun; failed runs are retried on the next invocation.

Public API::

    run_sweep(spec, out, workers=None, scheduler=None, client=None, progress=None,
              verify=False, dashboard=None) -> SweepResult
    plan_status(spec, out, verify=False) -> (runs, states)     # what a run would do
    execute_run(task) -> dict                                  # the worker-side task
"""
from __future__ import annotations

import contextlib
import json
import os
import secrets
import shutil
import socket
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import TextIO

from vbi_ros import _malloc
from vbi_ros.errors import ConfigError
from vbi_ros.sweep import manifest as mf
from vbi_ros.sweep.plan import Run, plan_sweep
from vbi_ros.sweep.spec import SweepSpec

TOKEN_FILE = ".sweep-token"
LOCK_FILE = ".lock"
LOCK_DIR = ".locks"
JOURNAL = "journal.jsonl"
MANIFEST = "manifest.csv"
#: seconds between manifest rewrites while running (the journal is written per run)
MANIFEST_EVERY = 10.0


def default_workers() -> int:
    """Worker processes for the local cluster: the CPUs this process may use."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # not Linux
        return max(1, os.cpu_count() or 1)


def _one_line(exc: BaseException) -> str:
    text = " ".join(str(exc).split())
    return f"{type(exc).__name__}: {text}" if text else type(exc).__name__


# ---------------------------------------------------------------------------------------------
# the worker side


def bag_scenario_hash(bag_dir: str | Path) -> str | None:
    """scenario_hash of the scenario stored in a bag's metadata.yaml (None if absent/unreadable)."""
    from vbi_ros.bags.reader import read_metadata_yaml
    from vbi_ros.sim import scenario as sc

    try:
        custom = read_metadata_yaml(bag_dir).get("custom_data") or {}
        return sc.scenario_hash(sc.scenario_from_dict(json.loads(custom["vbi_ros.scenario"])))
    except Exception:  # noqa: BLE001 - any unreadable bag is "not this run's bag"
        return None


def bag_labels(bag_dir: str | Path) -> dict:
    """Manifest labels from the ground truth stored in a bag's metadata.yaml."""
    from vbi_ros.bags.reader import read_metadata_yaml

    custom = read_metadata_yaml(bag_dir).get("custom_data") or {}
    return mf.labels_from_ground_truth(json.loads(custom["vbi_ros.ground_truth"]))


@contextlib.contextmanager
def _bag_lock(out: Path, name: str):
    """Exclusive lock DIR/.locks/<name> while a bag is checked and written: a task still
    running for a client that was killed (on a shared cluster) finishes before a resumed
    sweep touches the same bag. Blocking; released by the OS if the process dies."""
    d = out / LOCK_DIR
    d.mkdir(exist_ok=True)
    with open(d / name, "a") as fh:
        try:
            import fcntl
        except ImportError:  # pragma: no cover - not POSIX
            yield
            return
        fcntl.flock(fh.fileno(), fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(fh.fileno(), fcntl.LOCK_UN)


def execute_run(task: dict) -> dict:
    """Run one simulation into its bag (on a worker). Never raises: returns
    ``{"hash", "run_id", "status": "done"|"failed", "error", "labels", "wall_s", "host"}``.

    ``task``: ``hash`` (full scenario hash), ``run_id``, ``scenario`` (resolved dict), ``bag``
    (absolute path), ``out`` (absolute sweep folder), ``token`` (content of DIR/.sweep-token),
    ``compression``.
    """
    _malloc.tune()   # on the worker, once (see vbi_ros/_malloc.py)
    t0 = time.monotonic()
    host = socket.gethostname()
    res = {"hash": task["hash"], "run_id": task["run_id"], "host": host, "labels": None,
           "error": None}
    bag = Path(task["bag"])
    wrote = False
    try:
        from vbi_ros.bags.headless import write_bag
        from vbi_ros.bags.reader import read_bag
        from vbi_ros.errors import BagError
        from vbi_ros.sim import scenario as sc
        from vbi_ros.sim.simulation import Simulation

        tok = Path(task["out"]) / TOKEN_FILE
        if not tok.is_file() or tok.read_text().strip() != task["token"]:
            raise ConfigError(f"worker on {host} does not see the sweep folder {task['out']} "
                              "(workers need a shared filesystem at the same path)")
        scn = sc.scenario_from_dict(task["scenario"], source=f"run {task['run_id']}")
        if sc.scenario_hash(scn) != task["hash"]:
            raise ConfigError(f"worker on {host} resolves the scenario differently (hash "
                              "mismatch): it runs another vbi_ros version than the client")
        with _bag_lock(Path(task["out"]), bag.name):
            if bag.exists():
                if (bag / "metadata.yaml").is_file() and bag_scenario_hash(bag) == task["hash"]:
                    res.update(status="done", labels=bag_labels(bag))
                    res["wall_s"] = time.monotonic() - t0
                    return res
                if not bag.is_dir():
                    raise BagError(f"{bag}: exists and is not a directory; remove it")
                shutil.rmtree(bag)  # an incomplete bag of this run, left by a kill
            bag.parent.mkdir(parents=True, exist_ok=True)
            sim = Simulation(scn)
            wrote = True
            write_bag(sim, bag, compression=task.get("compression", "none"), progress=False)
            read_bag(bag)  # the bag decodes completely (every file listed, every chunk CRC)
            res.update(status="done", labels=mf.labels_from_ground_truth(sim.ground_truth()))
    except Exception as exc:  # noqa: BLE001 - recorded in the manifest, the sweep goes on
        if wrote and bag.is_dir():
            shutil.rmtree(bag, ignore_errors=True)
        res.update(status="failed", error=_one_line(exc))
    res["wall_s"] = time.monotonic() - t0
    return res


# ---------------------------------------------------------------------------------------------
# the client side


@dataclass
class SweepResult:
    """What a sweep invocation did. Counts are over all planned runs."""

    out: Path
    manifest: Path
    total: int
    done: int
    failed: int
    pending: int
    skipped: int          # complete before this invocation
    executed: int         # submitted by this invocation
    rows: list = field(default_factory=list)


def _ensure_dir(out: Path) -> str:
    out.mkdir(parents=True, exist_ok=True)
    if not out.is_dir():
        raise ConfigError(f"--out {out}: not a directory")
    tok = out / TOKEN_FILE
    if not tok.is_file():
        tmp = out / (TOKEN_FILE + ".tmp")
        tmp.write_text(secrets.token_hex(16) + "\n")
        os.replace(tmp, tok)
    return tok.read_text().strip()


class _Lock:
    """An exclusive lock on DIR/.lock (released by the OS if the process dies)."""

    def __init__(self, out: Path):
        self.path = out / LOCK_FILE
        self.fh = None

    def __enter__(self):
        self.fh = open(self.path, "a+")
        try:
            import fcntl

            fcntl.flock(self.fh.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
        except ImportError:  # pragma: no cover - not POSIX: no lock
            pass
        except OSError:
            self.fh.close()
            raise ConfigError(f"--out {self.path.parent}: another sweep is running there") from None
        return self

    def __exit__(self, *exc):
        self.fh.close()


def _state(out: Path, run: Run, journal: dict, verify: bool) -> str:
    """'invalid' | 'complete' | 'todo' for one planned run."""
    if not run.valid or run.bag is None:   # no scenario, no bag
        return "invalid"
    bag = out / run.bag
    if not (bag / "metadata.yaml").is_file():
        return "todo"
    e = journal.get(run.hash)
    if not (e and e.get("status") == "done") and bag_scenario_hash(bag) != run.hash:
        return "todo"
    if verify:
        from vbi_ros.bags.reader import read_bag

        try:
            read_bag(bag)
        except Exception:  # noqa: BLE001 - damaged: rerun
            return "todo"
    return "complete"


def plan_status(spec: SweepSpec, out: str | Path, verify: bool = False):
    """The plan and each run's state ('invalid' | 'complete' | 'todo') against folder ``out``."""
    out = Path(out).resolve()
    runs = plan_sweep(spec)
    journal = mf.read_journal(out / JOURNAL)
    return runs, [_state(out, r, journal, verify) for r in runs]


def _row(run: Run, status: str, entry: dict | None, labels: dict | None) -> dict:
    row = {"run_id": run.run_id, "status": status, "scenario_hash": run.hash, "bag": run.bag,
           "sample": run.sample}
    row.update({f"set:{p}": v for p, v in run.params.items()})
    row.update({f"seed:{p}": v for p, v in run.seeds.items()})
    if labels:
        row.update(labels)
    if entry:
        row["wall_s"] = entry.get("wall_s")
        row["host"] = entry.get("host")
        if status == "failed":
            row["error"] = entry.get("error")
    if not run.valid:
        row["error"] = run.error
    return row


def _write_sweep_json(out: Path, spec: SweepSpec, runs: list[Run], base: dict) -> None:
    data = {"sweep": spec.model_dump(mode="json"), "source": spec.source,
            "base_scenario": base, "n_runs": len(runs)}
    tmp = out / "sweep.json.tmp"
    tmp.write_text(json.dumps(data, indent=1, sort_keys=True) + "\n")
    os.replace(tmp, out / "sweep.json")


class Progress:
    """done / failed / remaining and the rate, on one line (a terminal) or every few seconds."""

    def __init__(self, total: int, done: int, failed: int, stream: TextIO | None,
                 every: float = 5.0):
        self.total, self.done, self.failed = total, done, failed
        self.executed = 0
        self.stream = stream
        self.tty = bool(stream is not None and getattr(stream, "isatty", lambda: False)())
        self.every = every
        self.t0 = time.monotonic()
        self._last = -1e9

    def line(self) -> str:
        rem = self.total - self.done - self.failed
        el = time.monotonic() - self.t0
        rate = 60.0 * self.executed / el if el > 0 and self.executed else 0.0
        eta = f", eta {rem / rate:.1f} min" if rate > 0 and rem else ""
        return (f"sweep: {self.done} done, {self.failed} failed, {rem} remaining of {self.total}"
                f" | {rate:.1f} runs/min{eta}")

    def update(self, status: str | None = None, force: bool = False) -> None:
        if status == "done":
            self.done += 1
            self.executed += 1
        elif status == "failed":
            self.failed += 1
            self.executed += 1
        if self.stream is None:
            return
        now = time.monotonic()
        if self.tty:
            print("\r" + self.line().ljust(78), end="", file=self.stream, flush=True)
        elif force or now - self._last >= self.every:
            print(self.line(), file=self.stream, flush=True)
            self._last = now

    def finish(self) -> None:
        if self.stream is not None:
            if self.tty:
                print("\r" + self.line().ljust(78), file=self.stream, flush=True)
            else:
                print(self.line(), file=self.stream, flush=True)


def _client(workers: int | None, scheduler: str | None, dashboard: str | None):
    try:
        from dask.distributed import Client, LocalCluster
    except ImportError:
        raise ConfigError("vbi-ros sweep needs dask.distributed: pip install 'vbi_ros[sweep]'") from None
    if scheduler:
        try:
            client = Client(scheduler, timeout="30s")
        except OSError as exc:
            raise ConfigError(f"--scheduler {scheduler}: cannot connect ({_one_line(exc)})") from None
        return client, None
    n = default_workers() if workers is None else int(workers)
    if n < 1:
        raise ConfigError(f"--workers must be >= 1, got {n}")
    # without a dashboard the scheduler still serves HTTP (health, metrics): on a free port,
    # not the default 8787 another cluster may hold
    extra = {} if dashboard else {"scheduler_kwargs": {"dashboard": False,
                                                       "dashboard_address": ":0"}}
    cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True,
                           dashboard_address=dashboard, **extra)
    return Client(cluster), cluster


def run_sweep(spec: SweepSpec, out: str | Path, *, workers: int | None = None,
              scheduler: str | None = None, client=None, progress: TextIO | None = None,
              verify: bool = False, dashboard: str | None = None,
              wait_workers_s: float = 60.0) -> SweepResult:
    """Run every run of ``spec`` that is not complete in ``out``; write the manifest.

    Cluster: ``client`` (an existing ``dask.distributed.Client``), else ``scheduler``
    (address, e.g. ``tcp://host:8786``), else a LocalCluster of ``workers`` processes (default:
    one per CPU) with one thread each. ``progress``: a stream for the progress line (None:
    silent). ``verify``: also decode existing bags completely before trusting them.
    """
    if scheduler is not None and workers is not None:
        raise ConfigError("give --workers (local cluster) or --scheduler (existing one), not both")
    out = Path(out).resolve()
    base = spec.base_data()
    runs = plan_sweep(spec, base)
    token = _ensure_dir(out)
    with _Lock(out):
        _write_sweep_json(out, spec, runs, base)
        journal = mf.read_journal(out / JOURNAL)
        states = [_state(out, r, journal, verify) for r in runs]
        rows: dict[str, dict] = {}
        for r, st in zip(runs, states):
            if st == "complete" and r.bag is not None:   # complete: it has a bag
                e = journal.get(r.hash)
                lab = e.get("labels") if e and e.get("status") == "done" and e.get("labels") \
                    else bag_labels(out / r.bag)
                rows[r.run_id] = _row(r, "done", e, lab)
            elif st == "invalid":
                rows[r.run_id] = _row(r, "failed", None, None)
            else:
                rows[r.run_id] = _row(r, "pending", None, None)
        cols = mf.columns(spec.param_paths(), spec.seed_paths)
        man = out / MANIFEST

        def write():
            mf.write_manifest(man, cols, (rows[r.run_id] for r in runs))

        todo = [r for r, st in zip(runs, states) if st == "todo"]
        skipped = sum(st == "complete" for st in states)
        prog = Progress(len(runs), skipped, sum(st == "invalid" for st in states), progress)
        write()
        try:
            if todo:
                _execute(todo, out, token, spec, rows, prog, write, workers, scheduler, client,
                         dashboard, wait_workers_s)
            prog.finish()
        finally:
            write()  # also on Ctrl-C: what finished is in the manifest, the rest pending
    counts = {s: sum(row["status"] == s for row in rows.values()) for s in mf.STATUSES}
    return SweepResult(out, man, len(runs), counts["done"], counts["failed"], counts["pending"],
                       skipped, len(todo), [rows[r.run_id] for r in runs])


def _execute(todo, out, token, spec, rows, prog, write, workers, scheduler, client, dashboard,
             wait_workers_s):
    from dask.distributed import as_completed

    own = client is None
    cluster = None
    if own:
        client, cluster = _client(workers, scheduler, dashboard)
    futures = {}
    try:
        if scheduler and own:
            try:
                client.wait_for_workers(1, timeout=wait_workers_s)
            except TimeoutError:
                raise ConfigError(f"--scheduler {scheduler}: no worker joined within "
                                  f"{wait_workers_s:g} s") from None
        by_key = {}
        for r in todo:
            task = {"hash": r.hash, "run_id": r.run_id, "scenario": r.scenario,
                    "bag": str(out / r.bag), "out": str(out), "token": token,
                    "compression": spec.compression}
            f = client.submit(execute_run, task, key=f"vbi-run-{r.run_id}-{secrets.token_hex(4)}",
                              pure=False, retries=0)
            futures[f.key] = f
            by_key[f.key] = r
        prog.update(force=True)
        last_write = time.monotonic()
        with mf.Journal(out / JOURNAL) as journal:
            for f in as_completed(list(futures.values())):
                r = by_key[f.key]
                try:
                    res = f.result()
                except Exception as exc:  # noqa: BLE001 - a worker died, or was lost
                    res = {"hash": r.hash, "run_id": r.run_id, "status": "failed",
                           "error": _one_line(exc), "labels": None, "wall_s": None, "host": None}
                journal.append(res)
                rows[r.run_id] = _row(r, res["status"], res, res.get("labels"))
                prog.update(res["status"])
                if time.monotonic() - last_write >= MANIFEST_EVERY:
                    write()
                    last_write = time.monotonic()
                f.release()
    except BaseException:
        for f in futures.values():
            f.cancel()
        raise
    finally:
        if own:
            client.close()
            if cluster is not None:
                cluster.close()


__all__ = ["run_sweep", "plan_status", "execute_run", "SweepResult", "default_workers",
           "bag_scenario_hash", "bag_labels"]
