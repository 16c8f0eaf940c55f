"""The per-image statuses of :func:`.solve_batch`: their names, codes and messages.

One bad image never raises: each image gets one of :data:`STATUSES` and a message.  The engines
work with the small integer codes (an image's index in :data:`STATUSES`).
"""

from ..i18n import N_

CONVERGED = "converged"
TOO_FEW = "too_few_points"
DEGENERATE = "degenerate"
NO_SOLUTION = "no_solution"
NOT_CONVERGED = "not_converged"
BEHIND = "behind_camera"
STATUSES = (CONVERGED, TOO_FEW, DEGENERATE, NO_SOLUTION, NOT_CONVERGED, BEHIND)
_CODE = {s: k for k, s in enumerate(STATUSES)}
_PENDING = -1  # left by the compiled fast path to the exact numpy path
_MESSAGES = {
    CONVERGED: "",
    TOO_FEW: N_("fewer than 3 usable control points"),
    DEGENERATE: N_("control points coincide or lie on one line (ground or image)"),
    NO_SOLUTION: N_("no consistent pose (the pyramid found no centre, or the rays fit badly)"),
    NOT_CONVERGED: N_("the collinearity adjustment did not converge"),
    BEHIND: N_("a control point is behind the camera in the only solution found"),
}
