"""The thresholds the single solve and the batch engines share, in one leaf module.

Each is a ratio or count that decides what the solver trusts; both engines must use the same
values so that a batch result equals the single solve.
"""

# independent P3P starts are always tried up to this many points (the pyramid iteration's
# failure rate is measurable below it), and beyond it when the residuals look wrong
CHECK_ALWAYS_UP_TO = 6
MAX_EXTRA_STARTS = 4
# σ0 above this fraction of f (ray misalignment > 0.1 mrad, several pixels) triggers the check
PRECISION_RATIO = 1e-4
# σ0 above these fractions of f: a doubtful fit (1 mrad, tens of pixels), no pose at all (1.1°)
POOR_FIT_RATIO = 1e-3
NO_SOLUTION_RATIO = 2e-2
# another minimum within this factor of the best cost makes the pose ambiguous
AMBIGUOUS_COST_RATIO = 4.0
# a start this close to a found minimum (rotation, centre relative to distance) lies in its basin
SAME_BASIN = 1e-2
# leave-one-out residuals are reported up to this many used points (low redundancy)
LEAVE_ONE_OUT_UP_TO = 8
# the DLT (an estimate of f and the principal point) from this many points on
DLT_FROM = 6
