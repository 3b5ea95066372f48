"""Several instances are independent; fmi2Reset works; FMU state get/set/serialize is exact."""

from __future__ import annotations

import pytest

from cosim import paper_reference as paper
from cosim.fmu_io import FmuInstance
from cosim.validate import paper_currents

POSE = {f"q[{i}]": paper.Q_RAD[i - 1] for i in (1, 2, 3)}


def inputs_for(fmu, scale=1.0, qd=0.0):
    currents = paper_currents(fmu.start_values("parameter"))
    return {**POSE, **{f"I[{i}]": scale * c for i, c in enumerate(currents, start=1)},
            **{f"qd[{i}]": qd for i in (1, 2, 3)}, "I_jaw": 0.4 * scale}


def test_instances_with_different_parameters_are_independent(estimator_fmu):
    a = FmuInstance(estimator_fmu, instance_name="a")
    b = FmuInstance(estimator_fmu, instance_name="b")
    try:
        a.initialize({**inputs_for(a), "mu": 0.5})
        b.initialize({**inputs_for(b, scale=2.0), "mu": 0.25, "l[3]": 0.3})
        for _ in range(3):
            a.step(1e-3)
            b.step(1e-3)
        out_a, out_b = a.outputs(), b.outputs()
        assert out_a["F_g_required"] == pytest.approx(200.0, rel=1e-3)
        assert out_b["F_g_required"] != pytest.approx(out_a["F_g_required"], rel=1e-2)
        with FmuInstance(estimator_fmu, instance_name="alone") as alone:
            alone.initialize({**inputs_for(alone, scale=2.0), "mu": 0.25, "l[3]": 0.3})
            alone.step(1e-3)
            assert alone.outputs() == out_b
    finally:
        a.close()
        b.close()


def test_reset_returns_to_start_values(estimator_fmu):
    with FmuInstance(estimator_fmu) as fmu:
        fmu.initialize({**inputs_for(fmu), "mu": 0.3})
        fmu.step(1e-3)
        first = fmu.outputs()
        fmu.slave.reset()
        assert fmu.get(["mu", "I[1]"]) == {"mu": 0.5, "I[1]": 0.0}
        fmu.initialize({**inputs_for(fmu), "mu": 0.3})
        fmu.step(1e-3)
        assert fmu.outputs() == first


def test_state_round_trip_and_serialization_reproduce_outputs_exactly(estimator_fmu):
    with FmuInstance(estimator_fmu) as fmu:
        fmu.initialize({**inputs_for(fmu, qd=0.05), "freeze_steps": 3})
        for _ in range(2):
            fmu.step(1e-3)
        state = fmu.slave.getFMUstate()
        blob = fmu.slave.serializeFMUstate(state)
        fmu.set(inputs_for(fmu, scale=1.3, qd=-0.05))
        fmu.step(1e-3)
        fmu.step(1e-3)
        after = fmu.outputs()

        fmu.slave.setFMUstate(state)
        fmu.step(1e-3)
        fmu.step(1e-3)
        assert fmu.outputs() != after
        fmu.slave.setFMUstate(state)
        fmu.set(inputs_for(fmu, scale=1.3, qd=-0.05))
        fmu.step(1e-3)
        fmu.step(1e-3)
        assert fmu.outputs() == after

        restored = fmu.slave.deSerializeFMUstate(blob)
        fmu.slave.setFMUstate(restored)
        fmu.set(inputs_for(fmu, scale=1.3, qd=-0.05))
        fmu.step(1e-3)
        fmu.step(1e-3)
        assert fmu.outputs() == after
        fmu.slave.freeFMUstate(state)
        fmu.slave.freeFMUstate(restored)


def test_freeze_detection_state_survives_a_round_trip(estimator_fmu):
    frozen = 16
    with FmuInstance(estimator_fmu) as fmu:
        fmu.initialize({**inputs_for(fmu), "freeze_steps": 3})
        fmu.step(1e-3)
        state = fmu.slave.getFMUstate()
        for _ in range(3):
            fmu.step(1e-3)
        assert fmu.outputs()["status"] & frozen
        fmu.slave.setFMUstate(state)
        fmu.step(1e-3)
        assert not fmu.outputs()["status"] & frozen
        fmu.step(1e-3)
        assert fmu.outputs()["status"] & frozen
        fmu.slave.freeFMUstate(state)


def test_an_fmu_of_another_build_refuses_to_instantiate_cleanly(estimator_fmu, tmp_path):
    """All FMUs of a process share one imported gripforce: another build's FMU must not run on it."""
    import zipfile

    from gripforce.fmi_slave import CORE_VERSION_FILE

    other = tmp_path / "GripForceEstimator.fmu"
    with zipfile.ZipFile(estimator_fmu) as source, zipfile.ZipFile(other, "w") as target:
        for item in source.infolist():
            data = source.read(item.filename)
            if item.filename == f"resources/{CORE_VERSION_FILE}":
                assert data.decode().strip() != ""
                data = b"0.0.0-other-build\n"
            target.writestr(item, data)
    with pytest.raises(RuntimeError, match="instantiate(.|\n)*built with gripforce 0.0.0-other-build"):
        FmuInstance(other, instance_name="other_build")
