"""The estimator FMU in a host that is not Python: the plain C host of tests/c_host.

The host dlopens the FMU's library with RTLD_LOCAL and no LD_PRELOAD, runs the paper's case,
and must print the same outputs as FMPy does for the same inputs.
"""

from __future__ import annotations

import pytest
from fmpy import read_model_description

from c_host.build_host import csv_rows, run_host
from cosim import paper_reference as paper
from cosim.fmu_io import FmuInstance
from cosim.validate import paper_currents

OUTPUTS = ["tau[1]", "tau[2]", "tau[3]", "F_x", "F_y", "W", "W_min", "W_max", "F_g_required", "F_g",
           "slip_margin", "manipulability"]


def paper_inputs(parameters: dict) -> dict:
    currents = paper_currents(parameters)
    return {**{f"q[{i}]": paper.Q_RAD[i - 1] for i in (1, 2, 3)},
            **{f"I[{i}]": currents[i - 1] for i in (1, 2, 3)}, "I_jaw": 0.5}


def test_c_host_runs_the_paper_case_like_fmpy(c_host, estimator_fmu):
    vr = {v.name: v.valueReference for v in read_model_description(str(estimator_fmu)).modelVariables}
    with FmuInstance(estimator_fmu) as fmu:
        inputs = paper_inputs(fmu.start_values("parameter"))
        fmu.initialize(inputs)
        fmu.step(1e-3)
        expected = fmu.get(OUTPUTS)
    sets = [f"set:{vr[name]}={value!r}" for name, value in inputs.items()]
    gets = [f"get:{vr[name]}" for name in OUTPUTS]
    result = run_host(c_host, estimator_fmu, ["0.003", "0.001", *sets, *gets], ("--instances", "2"))
    assert result.returncode == 0, result.stderr
    rows = csv_rows(result.stdout)
    assert len(rows) == 3
    for row in rows:
        for k in range(2):
            got = dict(zip(OUTPUTS, row[1 + k * len(OUTPUTS): 1 + (k + 1) * len(OUTPUTS)]))
            assert got == pytest.approx(expected, rel=1e-15, abs=1e-12)
    assert expected["F_y"] == pytest.approx(-100.0, abs=0.5)


def test_c_host_sees_fmi2_discard_on_nan_input(c_host, estimator_fmu):
    vr = {v.name: v.valueReference for v in read_model_description(str(estimator_fmu)).modelVariables}
    result = run_host(c_host, estimator_fmu, ["0.002", "0.001", f"set:{vr['I[2]']}=nan", f"get:{vr['W']}"],
                      ("--log",))
    assert result.returncode == 2
    assert "I[2]" in result.stderr and "nan" in result.stderr


def test_c_host_steps_with_the_c_kernel(c_host, estimator_fmu):
    """The embedded interpreter of a C host loads the FMU's C kernel through ctypes too."""
    vr = {v.name: v.valueReference for v in read_model_description(str(estimator_fmu)).modelVariables}
    result = run_host(c_host, estimator_fmu, ["0.002", "0.001", f"get:{vr['W']}"], ("--log",))
    assert result.returncode == 0, result.stderr
    assert "steps with the C kernel" in result.stderr, result.stderr
