"""A fixed-step Gauss-Seidel co-simulation master over fmpy.fmi2.FMU2Slave instances.

Data flow: components step in the order the system lists them. A component's inputs are set
from the latest outputs of their sources just before it steps, so a connection from an
earlier component carries that component's output at the end of the same macro step (no
delay), and a connection from a later component (a feedback) carries the previous step's
value: a one-step delay, which the system names (``System.delayed_connections``).

Time is ``t_segment + k * step_size`` for integer k within each constant-step segment (no
accumulated floating time); a step-size change starts a new segment. Start
values come from each FMU's model description; parameters given to the master override them.
Per component and step there is one batched getReal/getInteger/getBoolean and one setReal.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Optional

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Slave, fmi2Discard

from .faults import SensorFault
from .system import System

_NUMPY_TYPES = {"Real": np.float64, "Integer": np.int64, "Boolean": np.bool_}


@dataclass
class _Port:
    component: "_Instance"
    names: list[str]
    refs: list[int]


class _Instance:
    """One FMU instance with its output buffers, by FMI type."""

    def __init__(self, name: str, fmu_path: Path, unzip_dir: str):
        self.name = name
        self.description = read_model_description(str(fmu_path))
        self.variables = {v.name: v for v in self.description.modelVariables}
        self.slave = FMU2Slave(guid=self.description.guid, unzipDirectory=unzip_dir,
                               modelIdentifier=self.description.coSimulation.modelIdentifier,
                               instanceName=name)
        self.outputs = {t: [v.name for v in self.description.modelVariables
                            if v.causality == "output" and v.type == t] for t in _NUMPY_TYPES}
        self.output_refs = {t: [self.variables[n].valueReference for n in names] for t, names in self.outputs.items()}
        self.values: dict[str, list] = {t: [] for t in _NUMPY_TYPES}
        self.input_refs: list[int] = []
        self.input_sources: list[tuple["_Instance", str, int]] = []
        self.input_faults: list[tuple[int, SensorFault]] = []

    def typed(self, name: str, value):
        kind = self.variables[name].type
        return float(value) if kind == "Real" else int(value) if kind == "Integer" else bool(value)

    def set_values(self, values: dict):
        groups: dict[str, tuple[list, list]] = {}
        for name, value in values.items():
            if name not in self.variables:
                raise KeyError(f"{self.name} has no variable {name!r}")
            kind = self.variables[name].type
            refs, vals = groups.setdefault(kind, ([], []))
            refs.append(self.variables[name].valueReference)
            vals.append(self.typed(name, value))
        setters = {"Real": self.slave.setReal, "Integer": self.slave.setInteger, "Boolean": self.slave.setBoolean}
        for kind, (refs, vals) in groups.items():
            setters[kind](refs, vals)

    def read_outputs(self):
        slave, refs = self.slave, self.output_refs
        self.values["Real"] = slave.getReal(refs["Real"]) if refs["Real"] else []
        self.values["Integer"] = slave.getInteger(refs["Integer"]) if refs["Integer"] else []
        self.values["Boolean"] = slave.getBoolean(refs["Boolean"]) if refs["Boolean"] else []

    def apply_inputs(self, time: float):
        """Set the inputs from their sources (time [s]: the communication point, for faults)."""
        if self.input_refs:
            values = [src.values["Real"][k] for src, _, k in self.input_sources]
            for position, fault in self.input_faults:
                values[position] = fault.apply(time, values[position])
            self.slave.setReal(self.input_refs, values)


class CoSimulation:
    """Run ``system`` with the given FMUs (model identifier -> .fmu path)."""

    def __init__(self, system: System, fmus: dict[str, Path], parameters: dict[str, object],
                 step_size: float, stop_time: float, start_time: float = 0.0,
                 step_changes: Optional[list[tuple[float, float]]] = None,
                 faults: Optional[list[SensorFault]] = None):
        """``step_changes``: [(time [s], new step size [s])] in time order; ``faults`` on connected inputs."""
        self.system, self.start_time, self.stop_time = system, start_time, stop_time
        self.points = _communication_points(start_time, stop_time, [(start_time, step_size)] + list(step_changes or []))
        self.n_steps = len(self.points)
        unzipped = {model: extract(str(path)) for model, path in fmus.items()}
        self.instances = [_Instance(c.name, fmus[c.model], unzipped[c.model]) for c in system.components]
        self.by_name = {i.name: i for i in self.instances}
        self.parameters = _split_by_component(parameters, self.by_name)
        self._wire()
        for fault in faults or []:
            component, variable = fault.target.split(".", 1)
            target = self.by_name[component]
            ref = target.variables[variable].valueReference
            if ref not in target.input_refs:
                raise KeyError(f"fault target {fault.target!r} is not a connected input")
            target.input_faults.append((target.input_refs.index(ref), fault))

    def _wire(self):
        for connection in self.system.connections:
            src_comp, src_var = connection.source.split(".", 1)
            dst_comp, dst_var = connection.target.split(".", 1)
            source, target = self.by_name[src_comp], self.by_name[dst_comp]
            index = source.outputs["Real"].index(src_var)
            target.input_refs.append(target.variables[dst_var].valueReference)
            target.input_sources.append((source, src_var, index))

    def columns(self) -> list[tuple[str, type]]:
        return [("time", np.float64)] + [
            (f"{inst.name}.{name}", _NUMPY_TYPES[kind]) for inst in self.instances
            for kind in _NUMPY_TYPES for name in inst.outputs[kind]]

    def _row(self, time: float) -> tuple:
        row = [time]
        for inst in self.instances:
            for kind in _NUMPY_TYPES:
                row.extend(inst.values[kind])
        return tuple(row)

    def initialize(self):
        for inst in self.instances:
            inst.slave.instantiate()
            inst.slave.setupExperiment(startTime=self.start_time, stopTime=self.stop_time)
            inst.slave.enterInitializationMode()
            inst.set_values(self.parameters.get(inst.name, {}))
        for inst in self.instances:
            inst.read_outputs()
        for inst in self.instances:
            inst.apply_inputs(self.start_time)
            inst.slave.exitInitializationMode()
            inst.read_outputs()

    def run(self, progress: Optional[Callable[[int], None]] = None) -> np.ndarray:
        """Initialize, step to the stop time and return the results (FMPy's structured layout).

        A step a component discards (fmi2Discard: it refused its inputs and holds its
        outputs) is recorded in ``self.discards`` as (time, component) and the run goes on;
        fmi2Error or fmi2Fatal stops it.
        """
        self.discards: list[tuple[float, str]] = []
        result = np.zeros(self.n_steps + 1, dtype=self.columns())
        self.initialize()
        result[0] = self._row(self.start_time)
        try:
            for k, (time, h, next_time) in enumerate(self.points):
                for inst in self.instances:
                    inst.apply_inputs(time)
                    try:
                        inst.slave.doStep(currentCommunicationPoint=time, communicationStepSize=h)
                    except FMICallException as error:
                        if error.status != fmi2Discard:
                            raise
                        self.discards.append((time, inst.name))
                    inst.read_outputs()
                result[k + 1] = self._row(next_time)
                if progress is not None:
                    progress(k + 1)
        finally:
            self.terminate()
        return result

    def terminate(self):
        for inst in self.instances:
            inst.slave.terminate()
            inst.slave.freeInstance()


def _communication_points(start: float, stop: float, schedule: list[tuple[float, float]]):
    """[(t_k, h_k, t_k+1)]: within each constant-step segment t = t_segment + j h, j an integer."""
    points = []
    for index, (segment_start, h) in enumerate(schedule):
        segment_end = schedule[index + 1][0] if index + 1 < len(schedule) else stop
        if h <= 0.0 or segment_end <= segment_start:
            raise ValueError(f"step schedule {schedule}: steps must be > 0 and change times increasing")
        count = int(round((segment_end - segment_start) / h))
        if abs(count * h - (segment_end - segment_start)) > 1e-9 * max(1.0, abs(segment_end)):
            raise ValueError(f"segment [{segment_start}, {segment_end}] s is not a multiple of the step {h} s")
        for j in range(count):
            points.append((segment_start + j * h, h,
                           segment_end if j == count - 1 else segment_start + (j + 1) * h))
    return points


def _split_by_component(parameters: dict[str, object], instances: dict[str, _Instance]) -> dict[str, dict]:
    split: dict[str, dict] = {}
    for key, value in parameters.items():
        component, _, variable = key.partition(".")
        if component not in instances or not variable:
            raise KeyError(f"parameter {key!r}: expected '<component>.<variable>' with component in {list(instances)}")
        split.setdefault(component, {})[variable] = value
    return split


def write_csv(path: Path, result: np.ndarray):
    """FMPy's CSV layout (quoted header, one row per communication point, Booleans as 0/1), written fast."""
    names = result.dtype.names
    with open(path, "w") as out:
        out.write(",".join(f'"{n}"' for n in names) + "\n")
        columns = [result[n].tolist() for n in names]
        for row in zip(*columns):
            out.write(",".join(repr(v) if isinstance(v, float) else str(int(v)) for v in row) + "\n")
