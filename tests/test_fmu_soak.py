"""Long runs and many instances: bounded memory, independent instances, repeated load/unload."""

from __future__ import annotations

import math

import pytest
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

from cosim import paper_reference as paper
from cosim.fmu_io import FmuInstance
from cosim.validate import paper_currents

INPUTS = ["q[1]", "q[2]", "q[3]", "qd[1]", "qd[2]", "qd[3]", "I[1]", "I[2]", "I[3]", "I_jaw"]


def resident_kib() -> int:
    with open("/proc/self/status") as f:
        return next(int(line.split()[1]) for line in f if line.startswith("VmRSS:"))


def paper_input_values(parameters: dict, scale: float = 1.0) -> list[float]:
    return [*paper.Q_RAD, 0.0, 0.0, 0.0, *[scale * c for c in paper_currents(parameters)], 1.0]


@pytest.fixture(scope="module")
def unzipped(estimator_fmu):
    return read_model_description(str(estimator_fmu)), extract(str(estimator_fmu))


def slave(unzipped, name: str) -> FMU2Slave:
    description, directory = unzipped
    instance = FMU2Slave(guid=description.guid, unzipDirectory=directory,
                         modelIdentifier="GripForceEstimator", instanceName=name)
    instance.instantiate()
    return instance


def test_a_million_steps_with_bounded_resident_memory(unzipped):
    description, _ = unzipped
    refs = {v.name: v.valueReference for v in description.modelVariables}
    parameters = {v.name: float(v.start) for v in description.modelVariables
                  if v.causality == "parameter" and v.type == "Real"}
    inputs = [refs[n] for n in INPUTS]
    outputs = [v.valueReference for v in description.modelVariables if v.causality == "output" and v.type == "Real"]
    values = paper_input_values(parameters)
    fmu = slave(unzipped, "soak")
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    steps, warm_up = 1_000_000, 20_000
    start_kib = None
    for k in range(steps):
        if k == warm_up:
            start_kib = resident_kib()
        values[6] = values[6] + (1e-6 if k % 2 else -1e-6)
        fmu.setReal(inputs, values)
        fmu.doStep(currentCommunicationPoint=k * 1e-3, communicationStepSize=1e-3)
        last = fmu.getReal(outputs)
    end_kib = resident_kib()
    fmu.terminate()
    fmu.freeInstance()
    assert all(math.isfinite(v) for v in last)
    assert end_kib - start_kib < 8 * 1024, f"resident memory grew from {start_kib} KiB to {end_kib} KiB"


def test_ten_instances_alive_at_once_stay_independent(estimator_fmu):
    instances = [FmuInstance(estimator_fmu, instance_name=f"i{k}") for k in range(10)]
    try:
        for k, fmu in enumerate(instances):
            parameters = fmu.start_values("parameter")
            values = dict(zip(INPUTS, paper_input_values(parameters, scale=1.0 + 0.1 * k)))
            fmu.initialize({**values, "mu": 0.3 + 0.05 * k})
        for _ in range(5):
            for fmu in instances:
                fmu.step(1e-3)
        loads = [fmu.get(["W"])["W"] for fmu in instances]
        required = [fmu.get(["F_g_required"])["F_g_required"] for fmu in instances]
        for k in range(10):
            assert loads[k] == pytest.approx(loads[0] * (1.0 + 0.1 * k), rel=1e-9)
            assert required[k] == pytest.approx(loads[k] / (0.3 + 0.05 * k), rel=1e-12)
    finally:
        for fmu in instances:
            fmu.close()


def test_repeated_load_and_unload(unzipped):
    description, _ = unzipped
    parameters = {v.name: float(v.start) for v in description.modelVariables
                  if v.causality == "parameter" and v.type == "Real"}
    refs = {v.name: v.valueReference for v in description.modelVariables}
    start_kib = None
    for cycle in range(40):
        if cycle == 5:
            start_kib = resident_kib()
        fmu = slave(unzipped, f"cycle{cycle}")
        fmu.setupExperiment(startTime=0.0)
        fmu.enterInitializationMode()
        fmu.setReal([refs[n] for n in INPUTS], paper_input_values(parameters))
        fmu.exitInitializationMode()
        fmu.doStep(currentCommunicationPoint=0.0, communicationStepSize=1e-3)
        assert fmu.getReal([refs["F_y"]])[0] == pytest.approx(-100.0, abs=0.5)
        fmu.terminate()
        fmu.freeInstance()
    assert resident_kib() - start_kib < 8 * 1024
