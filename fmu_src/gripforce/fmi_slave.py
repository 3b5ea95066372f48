"""A pythonfmu slave driven by a variable table (see ``fmi_variables``).

It registers every row, keeps the values in one list indexed by value reference (fast
batched get/set), and writes a modelDescription.xml that passes ``fmpy.validation``: units
and UnitDefinitions, min/max, variabilities, InitialUnknowns. It never lets a Python
exception reach pythonfmu during a step, since pythonfmu turns one into fmi2Fatal.
"""

from __future__ import annotations

from xml.etree.ElementTree import Element, SubElement

from pythonfmu import Fmi2Slave
from pythonfmu.default_experiment import DefaultExperiment
from pythonfmu.enums import Fmi2Causality, Fmi2Status, Fmi2Variability
from pythonfmu.variables import Boolean, Integer, Real

from . import __version__ as CORE_VERSION
from .fmi_variables import UNITS, Variable, units_used

CORE_VERSION_FILE = "GRIPFORCE_VERSION"
"""Resource file holding the version of the gripforce package an FMU was built with."""

_PYTHONFMU_TYPES = {"Real": Real, "Integer": Integer, "Boolean": Boolean}
_CAUSALITY = {"input": Fmi2Causality.input, "parameter": Fmi2Causality.parameter, "output": Fmi2Causality.output}
_VARIABILITY = {name: getattr(Fmi2Variability, name) for name in ("fixed", "tunable", "continuous", "discrete")}


class TabledSlave(Fmi2Slave):
    """Base class: subclasses set ``table`` (list of Variable) and implement ``do_step``."""

    table: list[Variable] = []
    default_experiment = DefaultExperiment(start_time=0.0, stop_time=1.0, step_size=0.001)

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self._check_core_version()
        self.values = [v.start for v in self.table]
        self.vr = {v.name: i for i, v in enumerate(self.table)}
        self.is_parameter = [v.causality == "parameter" for v in self.table]
        self.parameters_changed = True
        for i, v in enumerate(self.table):
            self.register_variable(_PYTHONFMU_TYPES[v.type](
                v.name, causality=_CAUSALITY[v.causality], variability=_VARIABILITY[v.fmi_variability],
                description=v.description, getter=self._getter(i), setter=self._setter(i)))

    def _check_core_version(self):
        """All FMUs of a process share one imported ``gripforce``: refuse to run on another build's."""
        if not self.resources:
            return
        try:
            with open(f"{self.resources}/{CORE_VERSION_FILE}", encoding="utf-8") as f:
                built_with = f.read().strip()
        except OSError:
            return
        if built_with != CORE_VERSION:
            raise RuntimeError(f"{type(self).__name__} was built with gripforce {built_with}, but this process "
                               f"already imported gripforce {CORE_VERSION} from another FMU: use FMUs of one build")

    def _getter(self, i):
        return lambda: self.values[i]

    def _setter(self, i):
        def set_value(value):
            self.values[i] = value
            if self.is_parameter[i]:
                self.parameters_changed = True
        return set_value

    def named_values(self, causality: str) -> dict:
        return {v.name: self.values[i] for i, v in enumerate(self.table) if v.causality == causality}

    def get_real(self, vrs):
        values = self.values
        return [float(values[vr]) for vr in vrs]

    def set_real(self, vrs, values):
        store, is_parameter = self.values, self.is_parameter
        for vr, value in zip(vrs, values):
            store[vr] = value
            if is_parameter[vr]:
                self.parameters_changed = True

    def get_integer(self, vrs):
        return [int(self.values[vr]) for vr in vrs]

    def get_boolean(self, vrs):
        return [bool(self.values[vr]) for vr in vrs]

    def log_error(self, message: str):
        self.log(message, Fmi2Status.error)

    def log_warning(self, message: str):
        self.log(message, Fmi2Status.warning)

    def parameter_problems(self) -> list[str]:
        """'name = value: reason' for every parameter outside its declared range."""
        problems = []
        for i, v in enumerate(self.table):
            if v.causality == "parameter":
                reason = v.out_of_range(self.values[i])
                if reason:
                    problems.append(f"parameter {v.name} = {self.values[i]!r}: {reason}")
        return problems

    def internal_state(self) -> dict:
        """JSON-able state that is not a registered variable (saved with the FMU state)."""
        return {}

    def restore_internal_state(self, state: dict):
        pass

    def _get_fmu_state(self):
        state = super()._get_fmu_state()
        state["__internal__"] = self.internal_state()
        return state

    def _set_fmu_state(self, state):
        state = dict(state)
        internal = state.pop("__internal__", {})
        super()._set_fmu_state(state)
        self.restore_internal_state(internal)

    def to_xml(self, model_options=dict()) -> Element:
        root = super().to_xml(model_options)
        _add_units_and_ranges(root, self.table)
        _add_initial_unknowns(root, self.table)
        return root


def _add_units_and_ranges(root: Element, table: list[Variable]):
    unit_definitions = Element("UnitDefinitions")
    for name in units_used(table):
        unit = SubElement(unit_definitions, "Unit", name=name)
        SubElement(unit, "BaseUnit", {k: repr(e) if k == "factor" else str(e) for k, e in UNITS[name].items()})
    root.insert(list(root).index(root.find("CoSimulation")) + 1, unit_definitions)

    by_name = {v.name: v for v in table}
    for element in root.find("ModelVariables"):
        v = by_name[element.get("name")]
        typed = element.find(v.type)
        if v.unit:
            typed.set("unit", v.unit)
        for bound in ("min", "max"):
            value = getattr(v, bound)
            if value is not None:
                typed.set(bound, f"{value:.16g}" if v.type == "Real" else str(int(value)))


def _add_initial_unknowns(root: Element, table: list[Variable]):
    structure = root.find("ModelStructure")
    initial = SubElement(structure, "InitialUnknowns")
    for index, v in enumerate(table, start=1):
        if v.causality == "output":
            SubElement(initial, "Unknown", index=str(index))
