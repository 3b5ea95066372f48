"""Property-based fuzzing of the built estimator FMU: any inputs and parameters, no crash, no NaN.

Every case goes through FMPy into the FMU: a rejection must be fmi2Discard with a log
message naming the variable, and every Real output must stay finite whatever came in.
"""

from __future__ import annotations

import math

import pytest
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import fmi2Discard
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from cosim.fmu_io import FmuInstance
from gripforce import status
from gripforce.estimator_variables import estimator_variables

TABLE = estimator_variables()
INPUTS = [v.name for v in TABLE if v.causality == "input"]
REAL_PARAMETERS = [v for v in TABLE if v.causality == "parameter" and v.type == "Real"]
REAL_OUTPUTS = [v.name for v in TABLE if v.causality == "output" and v.type == "Real"]

wild_floats = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True, width=64),
    st.floats(min_value=-20.0, max_value=20.0),
    st.sampled_from([0.0, -0.0, 1e-300, -1e-300, 1e300, math.nan, math.inf, -math.inf]),
)


def parameter_values(v):
    plausible = st.floats(min_value=v.min if v.min is not None else -1e3,
                          max_value=v.max if v.max is not None else 1e3)
    return st.one_of(plausible, wild_floats)


cases = st.tuples(
    st.dictionaries(st.sampled_from(INPUTS), wild_floats, max_size=len(INPUTS)),
    st.dictionaries(st.sampled_from(REAL_PARAMETERS), st.none(), max_size=4).flatmap(
        lambda chosen: st.fixed_dictionaries({v.name: parameter_values(v) for v in chosen})),
    st.integers(min_value=1, max_value=3),
)


@pytest.fixture(scope="module")
def fmu(estimator_fmu):
    with FmuInstance(estimator_fmu, instance_name="fuzz") as instance:
        yield instance


@settings(max_examples=1200, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture,
                                                                    HealthCheck.too_slow])
@given(cases)
def test_any_input_and_parameter_gives_a_proper_status_and_finite_outputs(fmu, case):
    inputs, parameters, steps = case
    fmu.slave.reset()
    fmu.log.clear()
    fmu.initialize({**parameters, **inputs})
    for _ in range(steps):
        try:
            fmu.step(1e-3)
            refused = False
        except FMICallException as error:
            assert error.status == fmi2Discard
            refused = True
        outputs = fmu.outputs()
        assert all(math.isfinite(outputs[name]) for name in REAL_OUTPUTS), outputs
        flags = outputs["status"]
        assert refused == bool(flags & (status.INVALID_INPUT | status.INVALID_PARAMETER))
        if refused:
            text = " ".join(message for _, _, message in fmu.log)
            offending = [name for name in {**inputs, **parameters} if name in text]
            assert offending, fmu.log
