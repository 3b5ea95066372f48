"""Name-based access to one FMU instance over FMPy's FMU2Slave (for validation and tests).

The co-simulation master does not use this: it batches value references itself.
"""

from __future__ import annotations

from ctypes import byref
from pathlib import Path

from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave, defaultCallbacks, fmi2CallbackFunctions, fmi2CallbackLoggerTYPE
from fmpy.logging import addLoggerProxy


class FmuInstance:
    """One instantiated FMU, addressed by variable name; values keep their FMI types."""

    def __init__(self, fmu_path: Path | str, instance_name: str = "instance", unzip_dir: str | None = None,
                 capture_log: bool = True):
        """``capture_log``: turn FMU logging on and collect (status, category, message) in ``self.log``."""
        self.path = str(fmu_path)
        self.description = read_model_description(self.path)
        self.unzip_dir = unzip_dir or extract(self.path)
        self.variables = {v.name: v for v in self.description.modelVariables}
        kwargs = {"fmiCallLogger": None}
        self.slave = FMU2Slave(guid=self.description.guid, unzipDirectory=self.unzip_dir,
                               modelIdentifier=self.description.coSimulation.modelIdentifier,
                               instanceName=instance_name, **kwargs)
        self.log: list[tuple[int, str, str]] = []
        self._callbacks = None
        if capture_log:
            self._callbacks = fmi2CallbackFunctions()
            self._callbacks.logger = fmi2CallbackLoggerTYPE(self._on_log)
            self._callbacks.allocateMemory = defaultCallbacks.allocateMemory
            self._callbacks.freeMemory = defaultCallbacks.freeMemory
            addLoggerProxy(byref(self._callbacks))
        try:
            self.slave.instantiate(loggingOn=capture_log, callbacks=self._callbacks)
        except Exception as error:
            reasons = "; ".join(message for _, _, message in self.log)
            raise RuntimeError(f"{instance_name}: {error}" + (f": {reasons}" if reasons else "")) from error
        self.time = 0.0

    def _on_log(self, environment, instance_name, status, category, message):
        self.log.append((status, (category or b"").decode(errors="replace"), (message or b"").decode(errors="replace")))

    def start_values(self, causality: str) -> dict:
        return {v.name: _typed(v.type, v.start) for v in self.description.modelVariables
                if v.causality == causality and v.start is not None}

    def initialize(self, values: dict | None = None, start_time: float = 0.0):
        self.slave.setupExperiment(startTime=start_time)
        self.slave.enterInitializationMode()
        if values:
            self.set(values)
        self.slave.exitInitializationMode()
        self.time = start_time

    def set(self, values: dict):
        by_type: dict[str, tuple[list, list]] = {}
        for name, value in values.items():
            v = self.variables[name]
            refs, vals = by_type.setdefault(v.type, ([], []))
            refs.append(v.valueReference)
            vals.append(value)
        setters = {"Real": self.slave.setReal, "Integer": self.slave.setInteger, "Boolean": self.slave.setBoolean}
        for type_name, (refs, vals) in by_type.items():
            setters[type_name](refs, vals)

    def get(self, names) -> dict:
        getters = {"Real": self.slave.getReal, "Integer": self.slave.getInteger,
                   "Boolean": lambda refs: [bool(b) for b in self.slave.getBoolean(refs)]}
        return {name: getters[self.variables[name].type]([self.variables[name].valueReference])[0]
                for name in names}

    def outputs(self) -> dict:
        return self.get([n for n, v in self.variables.items() if v.causality == "output"])

    def step(self, step_size: float):
        """doStep; raises fmpy's exception on a status other than fmi2OK/fmi2Warning."""
        self.slave.doStep(currentCommunicationPoint=self.time, communicationStepSize=step_size)
        self.time += step_size

    def close(self):
        self.slave.terminate()
        self.slave.freeInstance()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


def _typed(type_name: str, text):
    if type_name == "Real":
        return float(text)
    if type_name == "Integer":
        return int(text)
    if type_name == "Boolean":
        return text in (True, "true", "1", 1)
    return text
