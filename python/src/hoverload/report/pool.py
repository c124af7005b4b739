"""The report's work queue: tasks run in this process (``jobs=1``) or in a pool of worker processes.

A task is a module-level function, its arguments and a priority; the caller submits tasks, also
while results come in (a figure as soon as its runs are flown), and :meth:`TaskPool.results`
yields ``(key, result)`` as tasks finish.  The lowest priority value is dispatched first, ties in
submission order; each worker holds one task at a time, so the order is kept on the client.

Workers are ``multiprocessing`` processes, one pipe each: forked when the client has no other
thread (fast: nothing to import again), else started from a fresh forkserver (a fork of a process
with other threads, a pytest session with Dask's left over say, can inherit a lock another thread
held), else spawned.  A task's function is called with a ``progress(done, total)`` keyword argument that
the worker forwards to the client.  A task that raises is reported as :class:`TaskError` naming
the task, with the worker's traceback; a worker that dies (a crash in an FMU, the OOM killer) is a
:class:`TaskError` naming the task it held, as soon as its process ends: the client never waits on
a dead worker.  Workers ignore SIGINT: Ctrl-C reaches the client, which terminates every worker
before it re-raises; a worker whose client disappears exits (parent-death signal on Linux, and a
check of its parent between tasks).
"""

from __future__ import annotations

import heapq
import multiprocessing as mp
import os
import signal
import sys
import threading
import traceback
from dataclasses import dataclass, field
from multiprocessing.connection import Connection, wait
from typing import Any, Callable, Iterator

__all__ = ["TaskError", "TaskPool", "default_jobs"]

Progress = Callable[[Any, int, int], None]
"""``progress(key, done, total)`` on the client: a task's progress (``(key, 0, 0)`` when it starts)."""


class TaskError(RuntimeError):
    """A task failed or its worker died; the message names the task."""


def default_jobs() -> int:
    """One worker per core this process may run on."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # not Linux
        return max(1, os.cpu_count() or 1)


@dataclass(order=True)
class _Task:
    priority: float
    seq: int
    key: Any = field(compare=False)
    label: str = field(compare=False)
    fn: Callable[..., Any] = field(compare=False)
    args: tuple[Any, ...] = field(compare=False)


class TaskPool:
    """Run submitted tasks with ``jobs`` workers (1: in this process); see the module docstring."""

    def __init__(self, jobs: int, progress: Progress | None = None) -> None:
        if jobs < 1:
            raise ValueError(f"jobs must be >= 1, got {jobs}")
        self.jobs = jobs
        self.progress = progress
        self._queue: list[_Task] = []
        self._seq = 0
        self._workers: list[_Worker] = []

    def submit(self, key: Any, label: str, fn: Callable[..., Any], *args: Any, priority: float = 0.0) -> None:
        """Queue ``fn(*args, progress=...)``; its result is yielded under ``key``."""
        heapq.heappush(self._queue, _Task(priority, self._seq, key, label, fn, args))
        self._seq += 1

    def __enter__(self) -> TaskPool:
        return self

    def __exit__(self, exc_type: object, *_: object) -> None:
        """Stop the workers; on an error or Ctrl-C, terminate them at once."""
        for worker in self._workers:
            worker.kill() if exc_type is not None else worker.stop()
        self._workers = []

    def results(self) -> Iterator[tuple[Any, Any]]:
        """``(key, result)`` of every task as it finishes, until nothing is queued or running."""
        return self._serial() if self.jobs == 1 else self._parallel()

    # -------------------------------------------------------------------------- in this process
    def _serial(self) -> Iterator[tuple[Any, Any]]:
        while self._queue:
            task = heapq.heappop(self._queue)
            report = None if self.progress is None else _bind(self.progress, task.key)
            if report is not None:
                report(0, 0)
            try:
                result = task.fn(*task.args, progress=report)
            except Exception as exc:
                raise TaskError(f"{task.label} failed: {type(exc).__name__}: {exc}") from exc
            yield task.key, result

    # -------------------------------------------------------------------------- worker processes
    def _parallel(self) -> Iterator[tuple[Any, Any]]:
        if not self._workers:
            self._workers = [_Worker(_start_context()) for _ in range(self.jobs)]
        while True:
            for worker in self._workers:
                if worker.task is None and self._queue:
                    task = heapq.heappop(self._queue)
                    worker.start(task)
                    if self.progress is not None:
                        self.progress(task.key, 0, 0)
            busy = [w for w in self._workers if w.task is not None]
            if not busy:
                return
            ready = wait([w.conn for w in busy] + [w.process.sentinel for w in busy])
            for worker in busy:
                if worker.conn in ready:
                    done = self._receive(worker)
                    if done is not None:
                        yield done
                elif worker.process.sentinel in ready:
                    raise worker.died()

    def _receive(self, worker: _Worker) -> tuple[Any, Any] | None:
        try:
            kind, *rest = worker.conn.recv()
        except (EOFError, OSError):
            raise worker.died() from None
        task = worker.task
        assert task is not None
        if kind == "progress":
            if self.progress is not None:
                self.progress(task.key, *rest)
            return None
        worker.task = None
        if kind == "failed":
            name, message, trace = rest
            raise TaskError(f"{task.label} failed in worker process {worker.process.pid}: {name}: {message}\n"
                            f"worker traceback:\n{trace.rstrip()}")
        return task.key, rest[0]


def _bind(progress: Progress, key: Any) -> Callable[[int, int], None]:
    return lambda done, total: progress(key, done, total)


def _start_context() -> Any:
    """The multiprocessing context of the workers (see the module docstring)."""
    methods = mp.get_all_start_methods()
    if "fork" in methods and threading.active_count() == 1:
        return mp.get_context("fork")
    return mp.get_context("forkserver" if "forkserver" in methods else "spawn")


class _Worker:
    """One worker process and the client's end of its pipe."""

    def __init__(self, ctx: Any) -> None:
        self.conn, child = ctx.Pipe(duplex=True)
        self.process = ctx.Process(target=_worker_main, args=(child,), daemon=True)
        self.process.start()
        child.close()
        self.task: _Task | None = None

    def died(self) -> TaskError:
        """The error of a worker whose process ended: the task it held and its exit code."""
        self.process.join(5)
        what = self.task.label if self.task is not None else "an idle worker"
        return TaskError(f"{what}: the worker process {self.process.pid} died (exit code {self.process.exitcode}) "
                         "while running it")

    def start(self, task: _Task) -> None:
        self.task = task
        self.conn.send((task.fn, task.args))

    def stop(self) -> None:
        try:
            self.conn.send(None)
        except OSError:
            pass
        self.process.join(10)
        if self.process.is_alive():
            self.kill()
        self.conn.close()

    def kill(self) -> None:
        if self.process.is_alive():
            self.process.terminate()
            self.process.join(2)
        if self.process.is_alive():
            self.process.kill()
            self.process.join(2)
        self.conn.close()


# ------------------------------------------------------------------------------ in the worker
def _die_with_parent() -> None:
    """Linux: SIGKILL this process when its parent ends (PR_SET_PDEATHSIG)."""
    if not sys.platform.startswith("linux"):
        return
    try:
        import ctypes

        ctypes.CDLL(None, use_errno=True).prctl(1, signal.SIGKILL, 0, 0, 0)  # PR_SET_PDEATHSIG = 1
    except (OSError, AttributeError):
        pass


def _worker_main(conn: Connection) -> None:
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    _die_with_parent()
    parent = os.getppid()  # the client, or the forkserver, which ends with the client
    progress = lambda done, total: conn.send(("progress", done, total))  # noqa: E731
    while True:
        while not conn.poll(1.0):
            if os.getppid() != parent:
                return
        try:
            message = conn.recv()
        except EOFError:
            return
        if message is None:
            return
        fn, args = message
        try:
            conn.send(("done", fn(*args, progress=progress)))
        except Exception as exc:  # noqa: BLE001 - sent to the client, which raises TaskError
            conn.send(("failed", type(exc).__name__, str(exc), traceback.format_exc()))
