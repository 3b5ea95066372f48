"""Status word of the estimator: a sum of bit flags, 0 when all is well.

The FMU's ``status`` output carries it; the table below also feeds the documentation.
"""

OK = 0
NEAR_SINGULAR = 1
INVALID_INPUT = 2
INVALID_PARAMETER = 4
CURRENT_SATURATED = 8
SENSOR_FROZEN = 16
STEP_SIZE_CHANGED = 32

FLAGS = (
    (NEAR_SINGULAR, "NEAR_SINGULAR",
     "smallest singular value of J below sigma_threshold: damped least-squares estimate used"),
    (INVALID_INPUT, "INVALID_INPUT",
     "an input is NaN, infinite or absurd (|I| > 10 I_max, |qd| > qd_max): doStep returns "
     "fmi2Discard and outputs hold their last valid values"),
    (INVALID_PARAMETER, "INVALID_PARAMETER",
     "a parameter is outside its [min, max] range: doStep returns fmi2Discard and outputs "
     "keep their safe values (zero load, grip not secure)"),
    (CURRENT_SATURATED, "CURRENT_SATURATED",
     "a motor current is at or beyond its sensor full scale I_max: the estimate is computed "
     "but is only a lower bound"),
    (SENSOR_FROZEN, "SENSOR_FROZEN",
     "a current reading has not changed by a single bit for freeze_steps steps"),
    (STEP_SIZE_CHANGED, "STEP_SIZE_CHANGED",
     "the communication step size differs from the previous step's by more than 1e-9 relative"),
)

STEP_SIZE_TOLERANCE = 1e-9
"""Relative difference below which two step sizes count as equal (masters that count time in
integer nanoseconds, such as libcosim, jitter by one unit in the last place)."""


def step_size_changed(previous: float, current: float) -> bool:
    return abs(current - previous) > STEP_SIZE_TOLERANCE * max(abs(current), abs(previous))


def describe(status: int) -> str:
    """Names of the flags set in ``status``, e.g. 'NEAR_SINGULAR|CURRENT_SATURATED'."""
    names = [name for bit, name, _ in FLAGS if status & bit]
    return "|".join(names) if names else "OK"
