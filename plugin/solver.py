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

A wrong link should end with its culprit named, not with nothing: when the solve finds no
consistent pose, or only a poor fit, and the analyst has not asked for the robust mode, the
core's robust solve (RANSAC over P3P poses, then the adjustment of the inliers) runs as well;
if it finds a pose leaving some points out, that is offered (:class:`RobustOffer`): the
pose, the points and how far they disagree with it.  The RANSAC draws are seeded, so the
same pairs always give the same offer.
"""

from __future__ import annotations

import time
import traceback
from dataclasses import dataclass, field, replace
from typing import Optional

from qgis.core import QgsApplication, QgsMessageLog, QgsTask
from qgis.PyQt.QtCore import QObject, QTimer, pyqtSignal

from ..core import ResectError, solve, to_dict
from ..core.report import format_text
from .compat import MSG_WARNING
from .i18n import core_text, tr
from .outcome_view import culprits_of
from .pairs import to_control_points

LOG_TAG = "Resect"
RANSAC_SEED = 0  # fixed: the live solve gives the same robust answer for the same pairs
# the core's failures a wrong link causes, after which the robust solve is tried
ROBUST_RETRY_CODES = ("no_solution", "not_converged", "behind_camera", "degenerate")
# the fewest used points for an offer: with one culprit left out, 4 remain and still check each other
MIN_POINTS_FOR_OFFER = 5


class NotReadyError(Exception):
    """Nothing to solve yet (no image, too few pairs): the message is a hint, not an error."""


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
    image: str = ""  # the image the pairs were picked on

    @property
    def robust(self) -> bool:
        return bool(self.options.get("robust"))

    def as_robust(self) -> SolveJob:
        return replace(self, options={**self.options, "robust": True, "seed": RANSAC_SEED})


@dataclass(frozen=True)
class SolveOutcome:
    job: SolveJob
    result: object  # core Resection
    report: dict  # core.report.to_dict
    text: str  # core.report.to_text
    seconds: float
    offer: Optional[RobustOffer] = None  # the robust solve's pose, when this one fits poorly


@dataclass(frozen=True)
class RobustOffer:
    """The robust solve's pose without some points: what the window offers after a failed or
    poor solve.  ``failure``: the job's own solve's message when it found no pose at all."""

    outcome: SolveOutcome
    ids: tuple  # the culprits' ids
    keys: tuple  # their pair keys
    disagreement_px: tuple  # |v| of each under the robust pose, in image pixels
    failure: Optional[str] = None


@dataclass(frozen=True)
class Answer:
    """What one request gives: an outcome, or an error (and the field it names), and maybe an offer."""

    outcome: Optional[SolveOutcome] = None
    error: Optional[str] = None
    field: Optional[str] = None
    offer: Optional[RobustOffer] = None


def build_job(camera, pairs, options: dict, control=None, image: str = "") -> SolveJob:
    """The job of the complete ``pairs`` (table order) with the inputs' ``options``.

    The control layer's CRS (``control.core_crs()``) goes to the core unless the frame is
    ``cartesian``; ``auto`` leaves the frame to the core (local with a CRS), ``local`` and
    ``grid`` ask for it.  ``robust`` asks for the core's robust mode (seeded RANSAC) and
    ``snoop`` chooses its data snooping (flag, iterate, off).
    """
    pairs = [p for p in pairs if p.complete]
    frame = options.get("frame")
    crs = control.core_crs() if control is not None and frame != "cartesian" else None
    extra = {"snoop": options.get("snoop") or "flag"}
    if options.get("robust"):
        extra.update(robust=True, seed=RANSAC_SEED)
    if crs:
        extra["crs"] = crs["wkt"]
        if frame in ("local", "grid"):
            extra["frame"] = frame
    return SolveJob(points=to_control_points(pairs), camera=camera, method=options["method"],
                    angles=options["angles"], unit=options["unit"], options=extra,
                    keys=tuple(p.key for p in pairs), image=image or "")


def run_job(job: SolveJob) -> SolveOutcome:
    """The pure part (safe in a worker thread): solve and format the report."""
    t0 = time.perf_counter()
    result = solve(job.points, job.camera, job.method, **job.options)
    report = to_dict(result, angles=job.angles, unit=job.unit)
    return SolveOutcome(job, result, report, format_text(report), time.perf_counter() - t0)


def _wants_offer(job: SolveJob, outcome: Optional[SolveOutcome], error: Optional[ResectError]) -> bool:
    """No consistent pose or a poor fit, the robust mode not already on, enough points to spare."""
    if job.robust or int(job.points.used.sum()) < MIN_POINTS_FOR_OFFER:
        return False
    if error is not None:
        return error.code in ROBUST_RETRY_CODES
    return any(w.get("code") == "poor_fit" for w in outcome.report.get("warnings") or [])


def robust_offer(job: SolveJob, failure: Optional[str] = None) -> Optional[RobustOffer]:
    """The robust solve of ``job`` as an offer: None when it fails too or leaves nobody out."""
    try:
        outcome = run_job(job.as_robust())
    except ResectError:
        return None
    if outcome.result.n_used < 4:
        return None  # a pose of 3 points checks nothing: no offer
    ids, keys, px = culprits_of(outcome)
    if not keys:
        return None
    return RobustOffer(outcome, ids, keys, px, failure)


def run_checked(job: SolveJob) -> Answer:
    """The job's solve, and the robust solve's offer after a failure or a poor fit."""
    try:
        outcome = run_job(job)
    except ResectError as exc:
        offer = robust_offer(job, str(exc)) if _wants_offer(job, None, exc) else None
        return Answer(error=core_text(exc), field=exc.field, offer=offer)
    if _wants_offer(job, outcome, None):
        outcome = replace(outcome, offer=robust_offer(job))
    return Answer(outcome=outcome)


class LiveSolver(QObject):
    """``schedule()`` on every change; emits ``solved``, ``failed`` or ``waiting``."""

    solved = pyqtSignal(object)  # SolveOutcome (its ``offer`` set after a poor fit)
    failed = pyqtSignal(str, object)  # the message, the input field it names (or None)
    offered = pyqtSignal(object)  # RobustOffer: no pose with every point, one without some
    waiting = pyqtSignal(str)  # nothing to solve yet: what is missing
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
        self.last_offer: Optional[RobustOffer] = None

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
        except NotReadyError as exc:
            self.last_outcome = self.last_offer = None
            self.waiting.emit(str(exc))
            return
        except ResectError as exc:
            self.last_outcome = self.last_offer = None
            self.failed.emit(core_text(exc), exc.field)
            return
        if job is None:
            return
        n_used = int(job.points.used.sum()) if len(job.points) else 0
        if n_used < self.MIN_POINTS:
            self.last_outcome = self.last_offer = None
            self.waiting.emit(tr("{0} control point(s) paired, {1} needed to solve")
                              .format(n_used, self.MIN_POINTS))
            return
        self.started.emit()
        if n_used <= self.SYNC_LIMIT:
            self._deliver(generation, self._safe_run(job))
        else:
            self._start_task(generation, job)

    @staticmethod
    def _safe_run(job) -> Answer:
        try:
            return run_checked(job)
        except Exception as exc:  # noqa: BLE001 - never a traceback dialog: log it, show one line
            QgsMessageLog.logMessage(traceback.format_exc(), LOG_TAG, MSG_WARNING)
            return Answer(error=tr("internal error in the solver: {0}").format(exc))

    def _start_task(self, generation, job):
        def work(task, job=job):
            return self._safe_run(job)

        def finished(exception, value=None, generation=generation):
            self._tasks.pop(generation, None)
            if exception is not None:
                value = Answer(error=str(exception))
            if value is None:
                return  # cancelled
            self._deliver(generation, value)

        task = QgsTask.fromFunction(tr("Resect: solving"), work, on_finished=finished)
        self._tasks[generation] = task
        QgsApplication.taskManager().addTask(task)

    def _deliver(self, generation, answer: Answer):
        if not self._alive or generation != self._generation:
            return  # a newer request superseded this one
        if answer.outcome is not None:
            self.last_outcome, self.last_offer = answer.outcome, answer.outcome.offer
            self.solved.emit(answer.outcome)
        elif answer.offer is not None:
            self.last_outcome, self.last_offer = None, answer.offer
            self.offered.emit(answer.offer)
        else:
            self.last_outcome = self.last_offer = None
            self.failed.emit(answer.error or "", answer.field)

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
