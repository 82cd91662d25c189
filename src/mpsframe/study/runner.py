"""Run a study's cases on a Dask cluster: one task per case, resumable.

- Cluster: a :class:`distributed.LocalCluster` of worker *processes* by
  default, each with one task slot (one case at a time) and ``threads`` numba
  threads, ``workers x threads <= cores``; or an existing cluster
  (``scheduler="tcp://host:8786"``), where each case uses
  ``cores // task slots`` numba threads of its worker unless ``threads`` is given.
- Cases never share a process: on a worker with several task slots (or on a
  threads-only cluster) each case runs in a child process
  (:func:`mpsframe.study.execute.shares_process`), because concurrent netCDF
  writes in one process are unsafe (measured: two concurrent cases in one
  process hang).
- A case that fails (numerically, by its config, by an exception) is a result.
- A worker that dies while running a case: the case is submitted once more;
  if its worker dies again it is recorded as ``worker_died``. The local cluster
  is started with ``allowed_failures=0`` so that this retry is the only one; an
  external scheduler applies its own ``distributed.scheduler.allowed-failures``
  first.
- After every finished case the results file is rewritten (atomically), so an
  interrupted study resumes where it stopped: cases whose results are present
  with a status in :data:`~mpsframe.study.results.DONE_STATUSES` are skipped.
"""

from __future__ import annotations

import logging
import os
import sys
import uuid
from dataclasses import dataclass, field

from mpsframe.study.results import DONE_STATUSES, build_dataset, load_records, write_dataset


@dataclass
class StudyRun:
    """What :func:`run_study` did.

    Attributes
    ----------
    dataset : xarray.Dataset
        The results (also written to ``study.results_path``).
    ran, skipped : list of str
        Case ids run now, and those taken from an earlier run.
    counts : dict
        Status -> number of cases, over the whole results.
    interrupted : bool
        True when the study was stopped by Ctrl-C (results so far written).
    """

    dataset: object
    ran: list = field(default_factory=list)
    skipped: list = field(default_factory=list)
    counts: dict = field(default_factory=dict)
    interrupted: bool = False


def local_cluster_size(workers=None, threads=None, cores=None) -> tuple[int, int]:
    """(workers, numba threads per worker) with workers x threads <= cores.

    Defaults: one numba thread per worker and one worker per core, which gives
    the most throughput for many small cases; ``threads`` > 1 trades workers for
    threads (``workers = cores // threads``). Explicit values that oversubscribe
    are reduced to fit.
    """
    cores = cores or os.cpu_count() or 1
    threads = max(1, min(threads or 1, cores))
    workers = max(1, min(workers or cores // threads, cores // threads))
    return workers, threads


def make_client(scheduler=None, workers=None, threads=None, processes=True):
    """A Dask client: to ``scheduler`` if given, else to a new LocalCluster.

    Returns
    -------
    (client, cluster or None, numba threads per worker or None)
        The local cluster has :func:`local_cluster_size` workers of one task slot
        each, ``NUMBA_NUM_THREADS`` set in their environment, no dashboard,
        ``allowed_failures=0`` (the runner retries a dead worker's case itself)
        and worker saturation 1 (no case waits queued on a worker).
    """
    from distributed import Client, LocalCluster

    if scheduler:
        return Client(scheduler), None, None
    import dask

    n, t = local_cluster_size(workers, threads)
    env = {"NUMBA_NUM_THREADS": str(t), "OMP_WAIT_POLICY": "passive"}
    # worker-saturation 1.0: a worker holds only the case it runs, so that a worker's
    # death costs no queued case its retry
    with dask.config.set({"distributed.scheduler.worker-saturation": 1.0}):
        cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=processes, dashboard_address=None,
                               silence_logs=logging.ERROR, scheduler_kwargs={"allowed_failures": 0},
                               **({"env": env} if processes else {}))
    return Client(cluster), cluster, t


def host_slots(client) -> dict:
    """Task slots (worker threads) per host of the cluster: ``{ip: slots}``.

    A case's default numba threads are ``cores // slots`` of its host, so that
    the workers sharing a machine do not oversubscribe its cores.
    """
    out = {}
    try:
        for w in client.scheduler_info()["workers"].values():
            out[w["host"]] = out.get(w["host"], 0) + int(w.get("nthreads", 1))
    except Exception:
        pass
    return out


def _is_worker_death(exc) -> bool:
    from distributed import KilledWorker

    try:
        from distributed.comm.core import CommClosedError
    except ImportError:  # pragma: no cover
        CommClosedError = ()
    return isinstance(exc, (KilledWorker, CommClosedError))


def _lost_record(case, attempt, reason, status="worker_died"):
    nan = float("nan")
    res = dict(status=status, reason=reason, failure_time=nan, end_time=nan, wall_time_s=nan, setup_time_s=nan, run_time_s=nan,
               steps=-1, particles=-1, particle_steps_per_s=nan, peak_memory_mb=nan, memory_increase_mb=nan,
               numba_threads=-1, worker="", attempts=attempt, output_path="", notes="; ".join(case.notes), config="", started="")
    return {"case_id": case.case_id, "result": res, "metrics": {}, "descriptors": {}}


class _Progress:
    """cases done / running / failed, as a tqdm bar (or plain lines when not a terminal)."""

    def __init__(self, total, enabled, stream=None):
        self.total, self.enabled = total, enabled
        self.stream = stream or sys.stderr
        self.done = self.failed = self.running = 0
        self.bar = None
        if enabled and total and getattr(self.stream, "isatty", lambda: False)():
            from tqdm import tqdm

            self.bar = tqdm(total=total, desc="study", unit="case", file=self.stream, leave=True, mininterval=0.5,
                            bar_format="{l_bar}{bar}| {n}/{total} cases [{elapsed}<{remaining}{postfix}]")
            self._postfix()

    def _postfix(self):
        if self.bar is not None:
            self.bar.set_postfix_str(f"running {self.running}, failed {self.failed}", refresh=True)

    def set_running(self, n):
        if n != self.running:
            self.running = n
            self._postfix()

    def finished(self, line, ok):
        self.done += 1
        self.failed += 0 if ok else 1
        if self.bar is not None:
            self.bar.write(line, file=self.stream)
            self.bar.update(1)
            self._postfix()
        elif self.enabled:
            print(f"[{self.done}/{self.total} done, {self.running} running, {self.failed} failed] {line}", file=self.stream)

    def close(self):
        if self.bar is not None:
            self.bar.close()


def _line(case, rec):
    r = rec["result"]
    st = r["status"]
    wall = r.get("wall_time_s")
    wall_s = f"{wall:.2f} s" if isinstance(wall, float) and wall == wall else "-"
    extra = ""
    if st == "failed":
        extra = f" at t={r['failure_time']:.4g} s: {r['reason']}"
    elif st != "completed":
        extra = f": {r['reason']}"
    m = rec.get("metrics") or {}
    shown = ", ".join(f"{k}={v:.4g}" for k, v in m.items() if v == v and k != "failed")
    return f"{case.case_id} {case.label}: {st}{extra} [{wall_s}]" + (f" {shown}" if shown and st == "completed" else "")


def run_study(study, scheduler=None, client=None, workers=None, threads=None, processes=True, rerun=(),
              progress=True, task=None, stream=None) -> StudyRun:
    """Run the cases of ``study`` that have no result yet; write and return the results.

    Parameters
    ----------
    study : mpsframe.study.spec.Study
    scheduler : str, optional
        Address of an existing Dask scheduler; default a new LocalCluster.
    client : distributed.Client, optional
        Use this client (and its cluster) instead; it is left open.
    workers, threads : int, optional
        Local cluster size (see :func:`local_cluster_size`); ``threads`` also sets
        the numba threads per case on an existing cluster. Defaults come from the
        study file's ``execution`` section.
    processes : bool
        Local cluster of processes (default) or threads of this process (numba
        threads and peak memory are then shared between cases).
    rerun : iterable of str
        Statuses to run again although present (``"all"`` for every case).
    progress : bool
        Show cases done / running / failed on ``stream`` (stderr).
    task : callable, optional
        The function run per case (default :func:`mpsframe.study.execute.run_case`).

    Returns
    -------
    StudyRun
    """
    from mpsframe.study.execute import run_case

    task = task or run_case
    stream = stream or sys.stderr
    workers = workers or study.spec.execution.workers
    threads = threads or study.spec.execution.threads
    rerun = set(rerun or ())
    old = load_records(study.results_path)
    ids = {c.case_id for c in study.cases}
    stale = [cid for cid in old if cid not in ids]
    if stale and progress:
        print(f"study: {len(stale)} result(s) in {study.results_path} belong to no current case (base or set changed); "
              "they are dropped from the rewritten file", file=stream)
    records = {cid: r for cid, r in old.items() if cid in ids}
    skip = [c.case_id for c in study.cases if c.case_id in records
            and "all" not in rerun and records[c.case_id]["result"].get("status") in DONE_STATUSES
            and records[c.case_id]["result"].get("status") not in rerun]
    todo = [c for c in study.cases if c.case_id not in skip]
    out = StudyRun(None, [], skip)
    if progress:
        print(f"study {study.name}: {len(study.cases)} cases, {len(skip)} already done, {len(todo)} to run "
              f"-> {study.results_path}", file=stream)
    for c in todo:
        records.pop(c.case_id, None)
    if not todo:
        out.dataset = build_dataset(study, records)
        write_dataset(out.dataset, study.results_path)
        out.counts = _counts(records)
        return out

    own_client = client is None
    cluster = None
    t_local = threads
    if own_client:
        client, cluster, t_local = make_client(scheduler, workers, threads, processes)
    token = uuid.uuid4().hex[:8]
    slots = host_slots(client) if not threads and cluster is None else None

    def submit(case, attempt):
        payload = {"case_id": case.case_id, "raw": case.raw, "notes": case.notes,
                   "output": str((study.outputs_dir / f"{case.case_id}.nc").resolve()),
                   "metrics": study.case_metrics(case), "threads": threads or (t_local if cluster is not None else None),
                   "keep_output": study.spec.keep_outputs, "attempt": attempt, "host_slots": slots}
        key = f"mpsframe-case-{case.case_id}-a{attempt}-{token}"
        return client.submit(task, payload, key=key, pure=False)

    from distributed import wait

    # At most as many cases in flight as the cluster has task slots: a case waits
    # here, not queued on a worker, so a worker's death kills only the case it runs.
    from collections import deque

    queue = deque((c, 1) for c in todo)
    pending = {}
    bar = _Progress(len(todo), progress, stream)
    try:
        while pending or queue:
            try:
                slots = max(1, sum(client.nthreads().values()))
            except Exception:
                slots = 1
            while queue and len(pending) < slots:
                case, attempt = queue.popleft()
                pending[submit(case, attempt)] = (case, attempt)
            bar.set_running(len(pending))
            try:
                done, _ = wait(list(pending), timeout=0.5, return_when="FIRST_COMPLETED")
            except TimeoutError:
                done = []
            for fut in done:
                case, attempt = pending.pop(fut)
                if fut.status == "finished":
                    rec = fut.result()
                elif fut.status == "cancelled":
                    continue
                else:
                    exc = fut.exception()
                    if _is_worker_death(exc) and attempt == 1:
                        queue.appendleft((case, 2))
                        if progress:
                            (bar.bar.write if bar.bar is not None else print)(
                                f"study: the worker running {case.case_id} ({case.label}) died; retrying once", file=stream)
                        continue
                    if _is_worker_death(exc):
                        rec = _lost_record(case, attempt, f"the worker running this case died {attempt} times ({type(exc).__name__})")
                    else:
                        rec = _lost_record(case, attempt, f"{type(exc).__name__}: {exc}", status="error")
                records[case.case_id] = rec
                out.ran.append(case.case_id)
                bar.running = len(pending)
                write_dataset(build_dataset(study, records), study.results_path)
                bar.finished(_line(case, rec), rec["result"]["status"] == "completed")
    except KeyboardInterrupt:
        out.interrupted = True
        for fut in pending:
            fut.cancel()
    finally:
        bar.close()
        if own_client:
            client.close()
            if cluster is not None:
                cluster.close()
    out.dataset = build_dataset(study, records)
    write_dataset(out.dataset, study.results_path)
    out.counts = _counts(records)
    return out


def _counts(records) -> dict:
    counts = {}
    for r in records.values():
        s = r["result"].get("status", "?")
        counts[s] = counts.get(s, 0) + 1
    return counts
