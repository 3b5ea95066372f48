"""The co-simulation system for the Open Simulation Platform (libcosim, via libcosimpy).

    python -m cosim.osp export SCENARIO [-o artifacts/osp/SCENARIO] [--stop-time T]
    python -m cosim.osp validate artifacts/osp/SCENARIO
    python -m cosim.osp run artifacts/osp/SCENARIO [--stop-time T] [-o result.csv]

``export`` writes a self-contained folder: ``OspSystemStructure.xml`` (the system of
``cosim.system.grip_force_system()``: simulators in stepping order, the scenario's parameter
values as ``<InitialValues>``, fixed-step algorithm), a copy of each FMU and, next to each FMU,
its OSP-IS sidecar ``<modelName>_OspModelDescription.xml``.

The sidecars' ``<VariableGroups>`` come from the ``group`` field of the FMUs' variable tables:
inputs and outputs of one kind and causality that share a base name (``q[1..3]``;
``F_x, F_y`` -> ``F``) form one group of at most 3 variables (OSP-IS allows 1 to 3), typed
Force, Torque, Current, Voltage, AngularDisplacement, AngularVelocity or LinearDisplacement.
No OSP-IS *ports* are declared: a port (e.g. AngularMechanicalPort = Torque + AngularVelocity)
needs the two groups in opposite causalities, which none of these FMUs has (the plant outputs
both its joint torques and velocities). The connections use those groups
(``<VariableGroupConnection>``), so they also exercise the sidecars.

libcosim checks neither the sidecars' units nor their group types, connects nothing for a group
name it cannot find on both sides, and segfaults on malformed XML or a sidecar without
``<VariableGroups>``: :func:`check_sidecar` checks each one (structure as the OSP-IS 1.0.0
schema prescribes, every reference an existing variable, units consistent with the
modelDescription and with the group's physical kind) before anything is shipped, and
:func:`check_system_structure` validates ``OspSystemStructure.xml`` against the XSD libcosim
itself embeds (read from the installed libcosimc library) and checks every name in it.
"""

from __future__ import annotations

import argparse
import re
import shutil
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Optional

import numpy as np

from .system import System, grip_force_system

OSP_SS_NS = "http://opensimulationplatform.com/MSMI/OSPSystemStructure"
OSP_MD_NS = "https://open-simulation-platform.com/OspModelDescription/1.0.0"
SYSTEM_STRUCTURE = "OspSystemStructure.xml"
SIDECAR_SUFFIX = "_OspModelDescription.xml"

GROUP_TYPES = {
    "force": "Force",
    "torque": "Torque",
    "voltage": "Voltage",
    "angular_velocity": "AngularVelocity",
    "current": "Current",
    "length": "LinearDisplacement",
    "angular_displacement": "AngularDisplacement",
}
"""``Variable.group`` kind -> OSP-IS 1.0.0 variable group element."""

SCHEMA_ORDER = ("Generic", "Force", "Torque", "Voltage", "Pressure", "LinearVelocity", "AngularVelocity", "Current",
                "VolumeFlowRate", "LinearDisplacement", "AngularDisplacement", "Charge", "Volume",
                "LinearAcceleration", "AngularAcceleration", "LinearMechanicalPort", "AngularMechanicalPort",
                "ElectromagneticPort")
"""The order the OSP-IS schema's VariableGroups sequence prescribes (the part this project can use)."""

PORTS = {"LinearMechanicalPort": ("Force", "LinearVelocity"), "AngularMechanicalPort": ("Torque", "AngularVelocity"),
         "ElectromagneticPort": ("Voltage", "Current")}
"""OSP-IS ports: exactly these two groups, in this order, of opposite causality."""

GROUP_DIMENSIONS = {
    "Force": {"kg": 1, "m": 1, "s": -2},
    "Torque": {"kg": 1, "m": 2, "s": -2},
    "Voltage": {"kg": 1, "m": 2, "s": -3, "A": -1},
    "AngularVelocity": {"rad": 1, "s": -1},
    "Current": {"A": 1},
    "LinearDisplacement": {"m": 1},
    "AngularDisplacement": {"rad": 1},
    "LinearVelocity": {"m": 1, "s": -1},
}
"""SI base-unit exponents each simple group type stands for (the unit of every variable in it)."""

MAX_GROUP_SIZE = 3
BASE_UNIT_ATTRIBUTES = ("kg", "m", "s", "A", "K", "mol", "cd", "rad", "factor", "offset")


# --------------------------------------------------------------------------------------------
# Variable groups and sidecars


@dataclass(frozen=True)
class Group:
    name: str
    type: str
    causality: str
    variables: tuple


def group_base(name: str) -> str:
    """Name of the group a variable belongs to: 'q[2]' -> 'q', 'F_x' -> 'F', 'W_min' -> 'W_min'."""
    base = re.sub(r"\[\d+\]$", "", name)
    return re.sub(r"_[xyz]$", "", base)


def variable_groups(table) -> list[Group]:
    """The OSP-IS groups of one FMU's variable table, in schema order."""
    groups: dict[tuple, list] = {}
    for v in table:
        if v.group is None or v.causality not in ("input", "output"):
            continue
        if v.group not in GROUP_TYPES:
            raise ValueError(f"{v.name}: unknown group kind {v.group!r}; known: {sorted(GROUP_TYPES)}")
        groups.setdefault((group_base(v.name), GROUP_TYPES[v.group], v.causality), []).append(v)
    result = []
    for (base, kind, causality), members in groups.items():
        if len(members) > MAX_GROUP_SIZE:
            raise ValueError(f"group {base!r} has {len(members)} variables; OSP-IS allows at most {MAX_GROUP_SIZE}")
        result.append(Group(base, kind, causality, tuple(members)))
    names = [g.name for g in result]
    duplicates = {n for n in names if names.count(n) > 1}
    if duplicates:
        raise ValueError(f"group names {sorted(duplicates)} are used twice (same base, other kind or causality)")
    return sorted(result, key=lambda g: SCHEMA_ORDER.index(g.type))


def sidecar_xml(table) -> bytes:
    """``<modelName>_OspModelDescription.xml`` of an FMU from its variable table."""
    from lxml import etree

    from gripforce.fmi_variables import UNITS

    groups = variable_groups(table)
    root = etree.Element(f"{{{OSP_MD_NS}}}OspModelDescription", {"version": "1.0"}, nsmap={None: OSP_MD_NS})
    units = etree.SubElement(root, f"{{{OSP_MD_NS}}}UnitDefinitions")
    for name in sorted({v.unit for g in groups for v in g.variables}):
        unit = etree.SubElement(units, f"{{{OSP_MD_NS}}}Unit", name=name)
        etree.SubElement(unit, f"{{{OSP_MD_NS}}}BaseUnit",
                         {k: repr(e) if k == "factor" else str(e) for k, e in UNITS[name].items()})
    container = etree.SubElement(root, f"{{{OSP_MD_NS}}}VariableGroups")
    for g in groups:
        element = etree.SubElement(container, f"{{{OSP_MD_NS}}}{g.type}", name=g.name)
        for v in g.variables:
            etree.SubElement(element, f"{{{OSP_MD_NS}}}Variable", ref=v.name, unit=v.unit)
    return etree.tostring(root, xml_declaration=True, encoding="UTF-8", pretty_print=True)


def _model_variables(model_description) -> dict:
    return {v.name: v for v in model_description.modelVariables}


EXPONENTS = ("kg", "m", "s", "A", "K", "mol", "cd", "rad")


def _normalized(get) -> tuple[dict, float, float]:
    """(SI exponents without zeros, factor, offset) of a BaseUnit given by an attribute getter."""
    exponents = {k: int(get(k) or 0) for k in EXPONENTS}
    return ({k: e for k, e in exponents.items() if e}, float(get("factor") or 1.0), float(get("offset") or 0.0))


def check_sidecar(xml: bytes, model_description) -> list[str]:
    """Problems of an OSP-IS 1.0.0 sidecar against the FMU it describes (empty list: fine to ship).

    ``model_description``: ``fmpy.read_model_description`` of the FMU. Checks what the OSP-IS
    schema prescribes for the elements used here (namespace, version, element order, 1 to 3
    Variables per simple group, ports with exactly their two groups of opposite causality,
    unique group names), what libcosim silently relies on (a VariableGroups element, existing
    variable names), and units: a Variable's unit must be its unit in the modelDescription, be
    defined (here or there; the same way where both define it) and have the dimension of the
    group's kind (Force: kg m s-2, ...). A group's variables must share one causality.
    """
    from lxml import etree

    try:
        root = etree.fromstring(xml)
    except etree.XMLSyntaxError as error:
        return [f"not well-formed XML: {error}"]
    q = f"{{{OSP_MD_NS}}}"
    if root.tag != f"{q}OspModelDescription":
        return [f"root element is {root.tag}, expected {q}OspModelDescription"]
    problems: list[str] = []
    if root.get("version") != "1.0":
        problems.append(f"version is {root.get('version')!r}, OSP-IS 1.0.0 requires '1.0'")
    tags = [c.tag.replace(q, "") for c in root if isinstance(c.tag, str)]
    if tags not in (["VariableGroups"], ["UnitDefinitions", "VariableGroups"]):
        problems.append(f"root children must be [UnitDefinitions,] VariableGroups (libcosim segfaults without "
                        f"VariableGroups), got {tags}")
    variables = _model_variables(model_description)
    md_units = {u.name: _normalized(lambda k, b=u.baseUnit: getattr(b, k, None) if b is not None else None)
                for u in model_description.unitDefinitions}
    units: dict[str, tuple] = {}
    for unit in root.findall(f"{q}UnitDefinitions/*"):
        name, bases = unit.get("name"), unit.findall(f"{q}BaseUnit")
        if unit.tag != f"{q}Unit" or not name or len(bases) > 1:
            problems.append("UnitDefinitions may only hold <Unit name=...> with at most one <BaseUnit>")
            continue
        if name in units:
            problems.append(f"unit {name!r} is defined twice")
        base = bases[0] if bases else None
        unknown = sorted(set(base.attrib if base is not None else ()) - set(BASE_UNIT_ATTRIBUTES))
        if unknown:
            problems.append(f"unit {name!r}: unknown BaseUnit attributes {unknown}")
        try:
            units[name] = _normalized(lambda k: base.get(k) if base is not None else None)
        except ValueError:
            problems.append(f"unit {name!r}: BaseUnit exponents must be integers")
            continue
        if name in md_units and md_units[name] != units[name]:
            problems.append(f"unit {name!r} is {units[name]} here but {md_units[name]} in the modelDescription")
    groups = root.find(f"{q}VariableGroups")
    if groups is None:
        return problems
    kinds = [g.tag.replace(q, "") for g in groups if isinstance(g.tag, str)]
    unknown = sorted(set(kinds) - set(SCHEMA_ORDER))
    if unknown:
        problems.append(f"unknown or unsupported variable group types {unknown}")
    positions = [SCHEMA_ORDER.index(k) for k in kinds if k in SCHEMA_ORDER]
    if positions != sorted(positions):
        problems.append(f"variable groups are out of the schema's order: {kinds}")
    names: list[str] = []

    def simple(group, kind: str) -> set:
        name = group.get("name")
        names.append(name)
        members = [c for c in group if isinstance(c.tag, str)]
        if not name:
            problems.append(f"a {kind} group has no name")
        if any(c.tag != f"{q}Variable" for c in members) or not 1 <= len(members) <= MAX_GROUP_SIZE:
            problems.append(f"group {name!r} ({kind}) must hold 1 to {MAX_GROUP_SIZE} <Variable> elements only")
        causalities = set()
        for c in members:
            ref, unit = c.get("ref"), c.get("unit")
            v = variables.get(ref)
            if v is None:
                problems.append(f"group {name!r}: variable {ref!r} is not in the modelDescription")
                continue
            causalities.add(v.causality)
            if v.type != "Real":
                problems.append(f"group {name!r}: {ref} is {v.type}; physical quantities need Real variables")
            if unit is not None and unit != v.unit:
                problems.append(f"group {name!r}: {ref} has unit {unit!r} here, {v.unit!r} in the modelDescription")
            used = unit or v.unit
            definition = units.get(used, md_units.get(used))
            if used is None or definition is None:
                problems.append(f"group {name!r}: the unit {used!r} of {ref} is defined nowhere")
            elif kind in GROUP_DIMENSIONS and definition[0] != GROUP_DIMENSIONS[kind]:
                problems.append(f"group {name!r} ({kind}): unit {used!r} of {ref} has dimension {definition[0]}, "
                                f"expected {GROUP_DIMENSIONS[kind]}")
        if len(causalities) > 1:
            problems.append(f"group {name!r} mixes causalities {sorted(causalities)}")
        return causalities

    for group, kind in zip([g for g in groups if isinstance(g.tag, str)], kinds):
        if kind in PORTS:
            names.append(group.get("name"))
            members = [c for c in group if isinstance(c.tag, str)]
            if [m.tag.replace(q, "") for m in members] != list(PORTS[kind]):
                problems.append(f"port {group.get('name')!r} ({kind}) must hold exactly {PORTS[kind]}")
                continue
            first, second = (simple(m, t) for m, t in zip(members, PORTS[kind]))
            if len(first) == len(second) == 1 and first == second:
                problems.append(f"port {group.get('name')!r}: its two groups must have opposite causalities")
        elif kind in GROUP_DIMENSIONS:
            simple(group, kind)
        elif kind in SCHEMA_ORDER:
            problems.append(f"group {group.get('name')!r}: {kind} groups are not generated by this project")
    duplicates = sorted({n for n in names if names.count(n) > 1})
    if duplicates:
        problems.append(f"group names used twice: {duplicates}")
    return problems


# --------------------------------------------------------------------------------------------
# OspSystemStructure.xml


def group_connections(system: System, tables: dict) -> list[tuple[str, str, str, str]]:
    """The system's connections as (source component, source group, target component, target group).

    Every connection of the system must be covered exactly, variable for variable in order;
    otherwise ValueError (a group connection would then connect something else or nothing).
    """
    models = {c.name: c.model for c in system.components}
    groups = {name: variable_groups(tables[model]) for name, model in models.items()}
    member = {(component, v.name): g for component, gs in groups.items() for g in gs for v in g.variables}
    pairs: dict[tuple, list] = {}
    for connection in system.connections:
        source = tuple(connection.source.split(".", 1))
        target = tuple(connection.target.split(".", 1))
        if source not in member or target not in member:
            raise ValueError(f"{connection}: an endpoint is in no variable group")
        key = (source[0], member[source].name, target[0], member[target].name)
        pairs.setdefault(key, []).append((source[1], target[1]))
    for (sc, sg, tc, tg), variables in pairs.items():
        source_group = next(g for g in groups[sc] if g.name == sg)
        target_group = next(g for g in groups[tc] if g.name == tg)
        expected = [(a.name, b.name) for a, b in zip(source_group.variables, target_group.variables)]
        if (len(source_group.variables) != len(target_group.variables) or source_group.type != target_group.type
                or sorted(variables) != expected):
            raise ValueError(f"connections {variables} between {sc}.{sg} and {tc}.{tg} are not a whole, ordered "
                             "group connection of one type: connect them variable by variable")
    return list(pairs)


def system_structure_xml(system: System, typed_parameters: dict, step_size: float, stop_time: float,
                         start_time: float = 0.0, tables: Optional[dict] = None, use_groups: bool = True) -> bytes:
    """OspSystemStructure.xml: simulators (stepping order), initial values, connections."""
    from lxml import etree

    from .ssp import variable_tables, xml_value

    tables = tables or variable_tables()
    root = etree.Element(f"{{{OSP_SS_NS}}}OspSystemStructure", {"version": "0.1"}, nsmap={None: OSP_SS_NS})

    def sub(parent, tag, text=None, **attributes):
        element = etree.SubElement(parent, f"{{{OSP_SS_NS}}}{tag}", {k: str(v) for k, v in attributes.items()})
        if text is not None:
            element.text = text
        return element

    sub(root, "StartTime", repr(float(start_time)))
    sub(root, "EndTime", repr(float(stop_time)))
    sub(root, "BaseStepSize", repr(float(step_size)))
    sub(root, "Algorithm", "fixedStep")
    simulators = sub(root, "Simulators")
    for component in system.components:
        simulator = sub(simulators, "Simulator", name=component.name, source=f"{component.model}.fmu",
                        stepSize=repr(float(step_size)))
        own = [(variable, kind, value) for name, variable, kind, value in typed_parameters.values()
               if name == component.name]
        if own:
            values = sub(simulator, "InitialValues")
            for variable, kind, value in own:
                sub(sub(values, "InitialValue", variable=variable), kind, value=xml_value(kind, value))
    connections = sub(root, "Connections")
    if use_groups:
        for source, source_group, target, target_group in group_connections(system, tables):
            c = sub(connections, "VariableGroupConnection")
            sub(c, "VariableGroup", simulator=source, name=source_group)
            sub(c, "VariableGroup", simulator=target, name=target_group)
    else:
        for connection in system.connections:
            c = sub(connections, "VariableConnection")
            for endpoint in (connection.source, connection.target):
                component, variable = endpoint.split(".", 1)
                sub(c, "Variable", simulator=component, name=variable)
    return etree.tostring(root, xml_declaration=True, encoding="UTF-8", pretty_print=True)


def embedded_system_structure_xsd() -> bytes:
    """The OspSystemStructure XSD that libcosim validates against, read from the installed libcosimc."""
    import libcosimpy

    library = Path(libcosimpy.__file__).parent / "libcosimc" / "libcosimc.so"
    data = library.read_bytes()
    marker = f'targetNamespace="{OSP_SS_NS}"'.encode()
    at = data.find(marker)
    start = data.rfind(b"<xs:schema", 0, at)
    end = data.find(b"</xs:schema>", at)
    if at < 0 or start < 0 or end < 0:
        raise RuntimeError(f"no embedded OspSystemStructure XSD in {library}")
    return data[start:end + len(b"</xs:schema>")]


def check_system_structure(folder: Path, system: System) -> list[str]:
    """Problems of an exported folder: XSD validity, names, FMUs and sidecars (empty list: fine)."""
    from fmpy import read_model_description
    from lxml import etree

    folder = Path(folder)
    problems = []
    document = etree.parse(str(folder / SYSTEM_STRUCTURE))
    schema = etree.XMLSchema(etree.fromstring(embedded_system_structure_xsd()))
    if not schema.validate(document):
        problems += [f"{SYSTEM_STRUCTURE}:{e.line}: {e.message}" for e in schema.error_log]
    q = f"{{{OSP_SS_NS}}}"
    root = document.getroot()
    if root.findtext(f"{q}Algorithm") != "fixedStep":
        problems.append("<Algorithm>fixedStep</Algorithm> is missing")
    descriptions, groups = {}, {}
    for simulator in root.iter(f"{q}Simulator"):
        name, source = simulator.get("name"), folder / simulator.get("source")
        if not source.exists():
            problems.append(f"simulator {name}: {source.name} is missing")
            continue
        md = read_model_description(str(source))
        descriptions[name] = _model_variables(md)
        sidecar = source.parent / f"{md.modelName}{SIDECAR_SUFFIX}"
        if not sidecar.exists():
            problems.append(f"simulator {name}: {sidecar.name} is missing")
        else:
            problems += [f"{sidecar.name}: {p}" for p in check_sidecar(sidecar.read_bytes(), md)]
            groups[name] = {g.get("name"): [v.get("ref") for v in g.iter(f"{{{OSP_MD_NS}}}Variable")]
                            for g in etree.parse(str(sidecar)).getroot().find(f"{{{OSP_MD_NS}}}VariableGroups")
                            if isinstance(g.tag, str)}
        for value in simulator.iter(f"{q}InitialValue"):
            variable = descriptions[name].get(value.get("variable"))
            typed = [c for c in value if isinstance(c.tag, str)]
            if variable is None:
                problems.append(f"simulator {name}: initial value for unknown variable {value.get('variable')!r}")
            elif variable.causality not in ("parameter", "input") or typed[0].tag != f"{q}{variable.type}":
                problems.append(f"simulator {name}: initial value of {variable.name} is not a {variable.type} "
                                f"parameter or input")
    connected = set()
    for connection in root.iter(f"{q}VariableConnection"):
        (a, b) = [(v.get("simulator"), v.get("name")) for v in connection.iter(f"{q}Variable")]
        for sim, var in (a, b):
            if var not in descriptions.get(sim, {}):
                problems.append(f"connection: {sim}.{var} does not exist")
        connected.add((a, b))
    for connection in root.iter(f"{q}VariableGroupConnection"):
        (a, b) = [(v.get("simulator"), v.get("name")) for v in connection.iter(f"{q}VariableGroup")]
        members = []
        for sim, group in (a, b):
            if group not in groups.get(sim, {}):
                problems.append(f"group connection: {sim} has no variable group {group!r} (libcosim would "
                                "silently connect nothing)")
            members.append(groups.get(sim, {}).get(group, []))
        if len(members[0]) != len(members[1]):
            problems.append(f"group connection {a} -> {b}: {len(members[0])} vs {len(members[1])} variables")
        connected.update(((a[0], x), (b[0], y)) for x, y in zip(*members))
    expected = {tuple(tuple(e.split(".", 1)) for e in (c.source, c.target)) for c in system.connections}
    if connected != expected:
        problems.append(f"connections differ from the system: missing {sorted(expected - connected)}, "
                        f"extra {sorted(connected - expected)}")
    return problems


def export_osp(scenario, fmus: dict[str, Path], out: Path, system: Optional[System] = None,
               parameters: Optional[dict] = None, use_groups: bool = True) -> Path:
    """Write the OSP folder of ``scenario`` to ``out`` (validated; ValueError if anything is wrong)."""
    from fmpy import read_model_description

    from .runner import scenario_parameters
    from .ssp import typed_parameters, variable_tables

    system = system or grip_force_system()
    tables = variable_tables()
    if parameters is None:
        parameters = scenario_parameters(scenario, fmus)
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    for model in sorted({c.model for c in system.components}):
        shutil.copy2(fmus[model], out / f"{model}.fmu")
        md = read_model_description(str(fmus[model]))
        xml = sidecar_xml(tables[model])
        problems = check_sidecar(xml, md)
        if problems:
            raise ValueError(f"{md.modelName}{SIDECAR_SUFFIX} is not valid:\n  " + "\n  ".join(problems))
        (out / f"{md.modelName}{SIDECAR_SUFFIX}").write_bytes(xml)
    (out / SYSTEM_STRUCTURE).write_bytes(system_structure_xml(
        system, typed_parameters(system, parameters, tables), scenario.step_size, scenario.stop_time,
        tables=tables, use_groups=use_groups))
    problems = check_system_structure(out, system)
    if problems:
        raise ValueError(f"{out / SYSTEM_STRUCTURE} is not valid:\n  " + "\n  ".join(problems))
    return out


# --------------------------------------------------------------------------------------------
# Running libcosim


def _require(ok: bool, what: str):
    if not ok:
        from libcosimpy._internal import get_last_error_message

        raise RuntimeError(f"libcosim: {what} failed: {get_last_error_message()}")


def run_execution(execution, system: System, step_size: float, stop_time: float, start_time: float = 0.0):
    """Step a libcosimpy ``CosimExecution`` to ``stop_time``; FMPy-style structured array.

    Rows are the communication points t_1 ... t_n (libcosim initialises on the first step, so
    there is no row at the start time); columns 'time' and '<component>.<output>' for every
    output of every component, in the order of the project's master.
    """
    from libcosimpy.CosimObserver import CosimObserver

    n_steps = int(round((stop_time - start_time) / step_size))
    observer = CosimObserver.create_last_value()
    _require(execution.add_observer(observer), "add_observer")
    columns: list[tuple[str, type]] = [("time", np.float64)]
    readers = []
    numpy_types = {0: np.float64, 1: np.int64, 3: np.bool_}
    getters = {0: observer.last_real_values, 1: observer.last_integer_values, 3: observer.last_boolean_values}
    for component in system.components:
        index = execution.slave_index_from_instance_name(component.name)
        if index is None:
            raise RuntimeError(f"libcosim has no slave named {component.name!r}")
        outputs = [v for v in execution.slave_variables(index) if v.causality == 2]
        for kind in (0, 1, 3):
            of_kind = [v for v in outputs if v.type == kind]
            columns += [(f"{component.name}.{v.name.decode()}", numpy_types[kind]) for v in of_kind]
            if of_kind:
                readers.append((getters[kind], index, [v.reference for v in of_kind]))
    result = np.zeros(n_steps, dtype=columns)
    for k in range(n_steps):
        _require(execution.step(1), f"step {k + 1}")
        row = [execution.status().current_time * 1e-9]
        for getter, index, refs in readers:
            row.extend(getter(index, refs))
        result[k] = tuple(row)
    return result


def run_osp(folder: Path, stop_time: Optional[float] = None, system: Optional[System] = None):
    """libcosim run of an exported folder (``CosimExecution.from_osp_config_file``)."""
    from libcosimpy.CosimExecution import CosimExecution
    from lxml import etree

    folder = Path(folder)
    root = etree.parse(str(folder / SYSTEM_STRUCTURE)).getroot()
    step_size = float(root.findtext(f"{{{OSP_SS_NS}}}BaseStepSize"))
    if stop_time is None:
        stop_time = float(root.findtext(f"{{{OSP_SS_NS}}}EndTime"))
    execution = CosimExecution.from_osp_config_file(str(folder))
    return run_execution(execution, system or grip_force_system(), step_size, stop_time)


def quiet_libcosim():
    """libcosim logs every FMI call at its default level: keep warnings and errors only."""
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level

    log_output_level(CosimLogLevel.WARNING)


def main(argv=None) -> int:
    from . import runner

    parser = argparse.ArgumentParser(prog="python -m cosim.osp", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    commands = parser.add_subparsers(dest="command", required=True)
    export = commands.add_parser("export", help="write OspSystemStructure.xml, FMUs and OSP-IS sidecars")
    runner.add_export_arguments(export, "default: artifacts/osp/SCENARIO")
    export.add_argument("--variable-connections", action="store_true",
                        help="connect variable by variable instead of by OSP-IS variable groups")
    validate = commands.add_parser("validate", help="check an exported folder (XSD, names, sidecars)")
    validate.add_argument("folder", type=Path)
    run = commands.add_parser("run", help="run an exported folder in libcosim, write CSV")
    run.add_argument("folder", type=Path)
    run.add_argument("--stop-time", type=float)
    run.add_argument("-o", "--output", type=Path, help="default: <folder>/libcosim.csv")
    run.add_argument("--verbose", action="store_true", help="keep libcosim's debug log")
    args = parser.parse_args(argv)

    if args.command == "export":
        scenario, fmus = runner.export_inputs(args)
        out = export_osp(scenario, fmus, args.output or runner.ARTIFACTS / "osp" / scenario.name,
                         use_groups=not args.variable_connections)
        print(f"wrote {out / SYSTEM_STRUCTURE} and its FMUs and sidecars (validated)")
        return 0
    if args.command == "validate":
        problems = check_system_structure(args.folder, grip_force_system())
        for problem in problems:
            print(problem)
        print(f"{len(problems)} problems in {args.folder}")
        return 1 if problems else 0

    return runner.run_to_csv("libcosim", lambda: run_osp(args.folder, args.stop_time),
                             args.output or args.folder / "libcosim.csv", args.verbose)


if __name__ == "__main__":
    sys.exit(main())
