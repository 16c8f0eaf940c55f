"""Live solving: every change re-solves, without ever freezing the interface.

Changes arrive in bursts (a drag, an import, typing a focal length), so a single-shot
QTimer of ``DELAY_MS`` gathers them into one solve.  A solve with its report takes
12-35 ms up to 60 points (measured here, core with its diagnostics: 4 points 20 ms,
30 points 12 ms, 60 points 34 ms, 200 points 92 ms, 400 points 260 ms), so up to
``SYNC_LIMIT`` used points it runs right there on the main thread — no visible pause, and
the result is deterministic for the analyst and the tests.  Bigger sets run in a QgsTask
(the core is pure numpy and touches no Qt object) and only the result of the newest request
is shown: each request carries a generation number and stale answers are dropped.

:func:`build_job` turns the pairs and the inputs into a :class:`SolveJob`; the solver calls
only the core (:func:`resect.core.solve`, :func:`resect.core.to_dict` and the report's text);
a :class:`ResectError` becomes the ``failed`` signal's one-line message, and so does any
other exception (logged with its traceback to the QGIS log, never shown as a dialog).
"""

from __future__ import annotations

import time
import traceback
from dataclasses import dataclass, field
from typing import Optional

from qgis.core import QgsApplication, QgsMessageLog, QgsTask
from qgis.PyQt.QtCore import QObject, QTimer, pyqtSignal

from ..core import ResectError, solve, to_dict
from ..core.report import format_text
from .compat import MSG_WARNING
from .i18n import tr
from .pairs import to_control_points

LOG_TAG = "Resect"


@dataclass(frozen=True)
class SolveJob:
    """Everything one solve needs; built on the main thread, then used read-only."""

    points: object  # core ControlPoints
    camera: object  # core Camera
    method: str = "auto"
    angles: str = "pok"
    unit: str = "deg"
    options: dict = field(default_factory=dict)  # extra keyword arguments the core's solve accepts
    keys: tuple = ()  # the pair keys, in the order of ``points``


@dataclass(frozen=True)
class SolveOutcome:
    job: SolveJob
    result: object  # core Resection
    report: dict  # core.report.to_dict
    text: str  # core.report.to_text
    seconds: float


def build_job(camera, pairs, options: dict, control=None) -> SolveJob:
    """The job of the complete ``pairs`` (table order) with the inputs' ``options``.

    The control layer's CRS (``control.core_crs()``) goes to the core unless the frame is
    ``cartesian``; ``auto`` leaves the frame to the core (local with a CRS), ``local`` and
    ``grid`` ask for it.
    """
    pairs = [p for p in pairs if p.complete]
    frame = options.get("frame")
    crs = control.core_crs() if control is not None and frame != "cartesian" else None
    extra = {}
    if crs:
        extra["crs"] = crs["wkt"]
        if frame in ("local", "grid"):
            extra["frame"] = frame
    return SolveJob(points=to_control_points(pairs), camera=camera, method=options["method"],
                    angles=options["angles"], unit=options["unit"], options=extra,
                    keys=tuple(p.key for p in pairs))


def run_job(job: SolveJob) -> SolveOutcome:
    """The pure part (safe in a worker thread): solve and format the report."""
    t0 = time.perf_counter()
    result = solve(job.points, job.camera, job.method, **job.options)
    report = to_dict(result, angles=job.angles, unit=job.unit)
    return SolveOutcome(job, result, report, format_text(report), time.perf_counter() - t0)


class LiveSolver(QObject):
    """``schedule()`` on every change; emits ``solved``, ``failed`` or ``waiting``."""

    solved = pyqtSignal(object)  # SolveOutcome
    failed = pyqtSignal(str)
    waiting = pyqtSignal(str)  # not enough points yet: what is missing
    started = pyqtSignal()

    DELAY_MS = 60
    SYNC_LIMIT = 50
    MIN_POINTS = 3

    def __init__(self, build_job, parent=None):
        """``build_job()`` returns a :class:`SolveJob`, or raises ResectError naming what is wrong."""
        super().__init__(parent)
        self._build_job = build_job
        self._timer = QTimer(self)
        self._timer.setSingleShot(True)
        self._timer.setInterval(self.DELAY_MS)
        self._timer.timeout.connect(self.solve_now)
        self._generation = 0
        self._tasks = {}
        self._alive = True
        self.last_outcome: Optional[SolveOutcome] = None

    def schedule(self):
        if self._alive:
            self._timer.start()

    def pending(self) -> bool:
        return self._timer.isActive() or bool(self._tasks)

    def solve_now(self):
        """Solve at once (the timer's slot; also for tests and the screenshot)."""
        self._timer.stop()
        if not self._alive:
            return
        self._generation += 1
        generation = self._generation
        try:
            job = self._build_job()
        except ResectError as exc:
            self.last_outcome = None
            self.failed.emit(str(exc))
            return
        if job is None:
            return
        n_used = int(job.points.used.sum()) if len(job.points) else 0
        if n_used < self.MIN_POINTS:
            self.last_outcome = None
            self.waiting.emit(tr("{0} control point(s) paired, {1} needed to solve")
                              .format(n_used, self.MIN_POINTS))
            return
        self.started.emit()
        if n_used <= self.SYNC_LIMIT:
            self._deliver(generation, *self._safe_run(job))
        else:
            self._start_task(generation, job)

    @staticmethod
    def _safe_run(job):
        try:
            return run_job(job), None
        except ResectError as exc:
            return None, str(exc)
        except Exception as exc:  # noqa: BLE001 - never a traceback dialog: log it, show one line
            QgsMessageLog.logMessage(traceback.format_exc(), LOG_TAG, MSG_WARNING)
            return None, tr("internal error in the solver: {0}").format(exc)

    def _start_task(self, generation, job):
        def work(task, job=job):
            return self._safe_run(job)

        def finished(exception, value=None, generation=generation):
            self._tasks.pop(generation, None)
            if exception is not None:
                value = (None, str(exception))
            if value is None:
                return  # cancelled
            self._deliver(generation, *value)

        task = QgsTask.fromFunction(tr("Resect: solving"), work, on_finished=finished)
        self._tasks[generation] = task
        QgsApplication.taskManager().addTask(task)

    def _deliver(self, generation, outcome, error):
        if not self._alive or generation != self._generation:
            return  # a newer request superseded this one
        if error is not None:
            self.last_outcome = None
            self.failed.emit(error)
        else:
            self.last_outcome = outcome
            self.solved.emit(outcome)

    def shutdown(self):
        """Stop the timer, drop running tasks' answers (unload)."""
        self._alive = False
        self._timer.stop()
        for task in list(self._tasks.values()):
            try:
                task.cancel()
            except RuntimeError:  # already deleted by the task manager
                pass
        self._tasks.clear()
