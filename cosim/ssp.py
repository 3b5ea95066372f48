"""The co-simulation system as an SSP 1.0 archive, run by FMPy and by libcosim.

    python -m cosim.ssp export SCENARIO [-o artifacts/ssp/SCENARIO.ssp] [--stop-time T]
    python -m cosim.ssp run artifacts/ssp/SCENARIO.ssp [--tool fmpy|libcosim] [-o result.csv]

The archive holds ``SystemStructure.ssd`` at its root, the three FMUs in ``resources/`` and the
scenario's parameter values in ``resources/<scenario>.ssv`` (names ``component.variable``),
all generated from ``cosim.system.grip_force_system()``, the FMUs' variable tables and
``cosim.runner.scenario_parameters``. One SSD serves both tools:

* FMPy (``fmpy.ssp.simulate_ssp``) reads SSP 1.0 namespaces only and parses, but never applies,
  ParameterBindings: :func:`fmpy_parameter_set` reads the .ssv for its ``parameter_set``
  argument (and repairs its Boolean values, see there). Declared input connectors must be
  connected (an unconnected one raises ``UnboundLocalError: start_p``); unconnected *output*
  connectors are fine and are how every output reaches FMPy's result.
* libcosim (``CosimExecution.from_ssp_file``) needs ``startElement`` on every connection, a
  type element on every connector, the literal prefixes ``ssd:``/``ssc:``/``ssv:``/``osp:``
  and an ``osp:FixedStepAlgorithm`` annotation (without it: segfault). It applies only
  *component-level* ParameterBindings with bare variable names (it ignores ``prefix`` and the
  system level), so each component also carries its share of the parameter set inline.
  ``numWorkerThreads="0"`` runs the FMUs on the calling thread: with pythonfmu FMUs, worker
  threads only contend for the GIL (about 20x slower).

Both tools run the connections Jacobi-style (every FMU steps, then values are exchanged), so
each connection adds a one-step delay compared with the project's Gauss-Seidel master; see
:func:`jacobi_depths` and docs/interop.md.
"""

from __future__ import annotations

import argparse
import sys
import zipfile
from pathlib import Path
from typing import Optional

from .system import System, grip_force_system

NS = {
    "ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription",
    "ssc": "http://ssp-standard.org/SSP1/SystemStructureCommon",
    "ssv": "http://ssp-standard.org/SSP1/SystemStructureParameterValues",
    "osp": "http://opensimulationplatform.com/SSP/OSPAnnotations",
}
SSD_NAME = "SystemStructure.ssd"
FMU_MIME = "application/x-fmu-sharedlibrary"


def variable_tables() -> dict:
    """Model identifier -> its FMU's variable table (the same rows ``fmubuild.specs`` builds from)."""
    from gripforce.estimator_variables import estimator_variables
    from models.load_variables import load_variables
    from models.plant_variables import plant_variables

    return {"GripForceEstimator": estimator_variables(), "GripForcePlant": plant_variables(),
            "GripForceLoad": load_variables()}


def typed_parameters(system: System, parameters: dict, tables: Optional[dict] = None) -> dict:
    """'component.variable' -> (component, variable, FMI type, value converted to that type)."""
    tables = tables or variable_tables()
    models = {c.name: c.model for c in system.components}
    typed = {}
    for key, value in parameters.items():
        component, _, variable = key.partition(".")
        if component not in models:
            raise KeyError(f"parameter {key!r}: no component {component!r} in the system")
        rows = {v.name: v for v in tables[models[component]]}
        if variable not in rows:
            raise KeyError(f"parameter {key!r}: {models[component]} has no variable {variable!r}")
        kind = rows[variable].type
        converted = float(value) if kind == "Real" else int(value) if kind == "Integer" else bool(value)
        typed[key] = (component, variable, kind, converted)
    return typed


def xml_value(kind: str, value) -> str:
    """Lossless XML text of a typed value (repr round-trips a float exactly)."""
    if kind == "Real":
        return repr(float(value))
    if kind == "Integer":
        return str(int(value))
    return "true" if value else "false"


def _e(parent, tag: str, **attributes):
    from lxml import etree

    prefix, _, name = tag.partition(":")
    return etree.SubElement(parent, f"{{{NS[prefix]}}}{name}", {k: str(v) for k, v in attributes.items()})


def _parameter_set(parent, name: str, entries: list[tuple[str, str, object]]):
    """An ssv:ParameterSet with (name, type, value) entries under ``parent`` (or as the root)."""
    from lxml import etree

    tag = f"{{{NS['ssv']}}}ParameterSet"
    attributes = {"version": "1.0", "name": name}
    root = etree.Element(tag, attributes, nsmap={"ssv": NS["ssv"]}) if parent is None else \
        etree.SubElement(parent, tag, attributes)
    values = _e(root, "ssv:Parameters")
    for parameter, kind, value in entries:
        p = _e(values, "ssv:Parameter", name=parameter)
        _e(p, f"ssv:{kind}", value=xml_value(kind, value))
    return root


def ssv_xml(name: str, typed: dict) -> bytes:
    """The scenario's parameter set, hierarchical names 'component.variable'."""
    from lxml import etree

    root = _parameter_set(None, name, [(key, kind, value) for key, (_, _, kind, value) in typed.items()])
    return etree.tostring(root, xml_declaration=True, encoding="UTF-8", pretty_print=True)


def connectors(system: System, tables: dict) -> dict[str, list]:
    """Component -> its declared connectors: the inputs it receives through a connection, then all outputs."""
    targets = {c.target for c in system.connections}
    declared = {}
    for component in system.components:
        rows = tables[component.model]
        inputs = [v for v in rows if v.causality == "input" and f"{component.name}.{v.name}" in targets]
        declared[component.name] = inputs + [v for v in rows if v.causality == "output"]
    return declared


def ssd_xml(system: System, scenario_name: str, typed: dict, step_size: float, stop_time: float,
            start_time: float = 0.0, tables: Optional[dict] = None) -> bytes:
    """SystemStructure.ssd (SSP 1.0) for ``system`` with the scenario's parameter bindings."""
    from lxml import etree

    from gripforce.fmi_variables import UNITS

    tables = tables or variable_tables()
    root = etree.Element(f"{{{NS['ssd']}}}SystemStructureDescription",
                         {"version": "1.0", "name": f"gripforce_{scenario_name}",
                          "generationTool": "gripforce cosim.ssp"}, nsmap=NS)
    top = _e(root, "ssd:System", name="gripforce",
             description="Load profile -> drive trains and arm statics -> grip-force estimator")
    bindings = _e(top, "ssd:ParameterBindings")
    _e(bindings, "ssd:ParameterBinding", source=f"resources/{scenario_name}.ssv")
    elements = _e(top, "ssd:Elements")
    units_used = set()
    declared = connectors(system, tables)
    for component in system.components:
        element = _e(elements, "ssd:Component", name=component.name, type=FMU_MIME,
                     source=f"resources/{component.model}.fmu")
        connector_list = _e(element, "ssd:Connectors")
        for v in declared[component.name]:
            c = _e(connector_list, "ssd:Connector", name=v.name, kind=v.causality)
            if v.type == "Real" and v.unit:
                _e(c, "ssc:Real", unit=v.unit)
                units_used.add(v.unit)
            else:
                _e(c, f"ssc:{v.type}")
        own = [(variable, kind, value) for component_name, variable, kind, value in typed.values()
               if component_name == component.name]
        if own:
            binding = _e(_e(element, "ssd:ParameterBindings"), "ssd:ParameterBinding")
            _parameter_set(_e(binding, "ssd:ParameterValues"), f"{scenario_name}.{component.name}", own)
    connections = _e(top, "ssd:Connections")
    for connection in system.connections:
        source_component, source_variable = connection.source.split(".", 1)
        target_component, target_variable = connection.target.split(".", 1)
        _e(connections, "ssd:Connection", startElement=source_component, startConnector=source_variable,
           endElement=target_component, endConnector=target_variable)
    units = _e(root, "ssd:Units")
    for name in sorted(units_used):
        unit = _e(units, "ssc:Unit", name=name)
        _e(unit, "ssc:BaseUnit", **{k: repr(e) if k == "factor" else e for k, e in UNITS[name].items()})
    experiment = _e(root, "ssd:DefaultExperiment", startTime=repr(float(start_time)), stopTime=repr(float(stop_time)))
    annotation = _e(_e(experiment, "ssd:Annotations"), "ssc:Annotation", type="com.opensimulationplatform")
    _e(_e(annotation, "osp:Algorithm"), "osp:FixedStepAlgorithm", baseStepSize=repr(float(step_size)),
       numWorkerThreads="0")
    return etree.tostring(root, xml_declaration=True, encoding="UTF-8", pretty_print=True)


def export_ssp(scenario, fmus: dict[str, Path], out: Path, system: Optional[System] = None,
               parameters: Optional[dict] = None) -> Path:
    """Write the SSP archive of ``scenario`` (a cosim.scenario.Scenario) to ``out`` and return it.

    ``parameters`` defaults to ``cosim.runner.scenario_parameters(scenario, fmus)``.
    """
    from .runner import scenario_parameters

    system = system or grip_force_system()
    tables = variable_tables()
    if parameters is None:
        parameters = scenario_parameters(scenario, fmus)
    typed = typed_parameters(system, parameters, tables)
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    with zipfile.ZipFile(out, "w", zipfile.ZIP_DEFLATED) as archive:
        archive.writestr(SSD_NAME, ssd_xml(system, scenario.name, typed, scenario.step_size, scenario.stop_time,
                                           tables=tables))
        archive.writestr(f"resources/{scenario.name}.ssv", ssv_xml(scenario.name, typed))
        for model in sorted({c.model for c in system.components}):
            archive.write(fmus[model], f"resources/{model}.fmu")
    return out


def ssv_resource(ssp_path: Path) -> str:
    """Name inside the archive of the .ssv bound at the system level."""
    from lxml import etree

    with zipfile.ZipFile(ssp_path) as archive:
        root = etree.fromstring(archive.read(SSD_NAME))
    binding = root.find("ssd:System/ssd:ParameterBindings/ssd:ParameterBinding", NS)
    if binding is None or not binding.get("source"):
        raise ValueError(f"{ssp_path}: no system-level ParameterBinding with a source")
    return binding.get("source")


def default_experiment(ssp_path: Path) -> tuple[float, float, float]:
    """(start time, stop time, base step size) from the SSD's DefaultExperiment."""
    from lxml import etree

    with zipfile.ZipFile(ssp_path) as archive:
        root = etree.fromstring(archive.read(SSD_NAME))
    experiment = root.find("ssd:DefaultExperiment", NS)
    algorithm = experiment.find("ssd:Annotations/ssc:Annotation/osp:Algorithm/osp:FixedStepAlgorithm", NS)
    return (float(experiment.get("startTime", 0.0)), float(experiment.get("stopTime")),
            float(algorithm.get("baseStepSize")))


def fmpy_parameter_set(ssp_path: Path):
    """``fmpy.ssp.ssd.read_ssv`` of the archive's .ssv, ready for ``simulate_ssp(parameter_set=...)``.

    read_ssv keeps every value as the XML string and simulate_ssp sets a Boolean as
    ``value != 0.0``, which makes "false" true; Boolean values are turned into bool here.
    """
    from fmpy.ssp.ssd import read_ssv

    parameter_set = read_ssv(str(ssp_path), resource=ssv_resource(ssp_path))
    for parameter in parameter_set.parameters:
        if parameter.type == "Boolean":
            parameter.value = parameter.value.strip().lower() in ("true", "1")
    return parameter_set


def run_fmpy(ssp_path: Path, stop_time: Optional[float] = None, step_size: Optional[float] = None):
    """``fmpy.ssp.simulate_ssp`` of the archive with its parameter set; FMPy's structured array.

    Row k holds the values *after* step k but is labelled with the step's start time
    (accumulated as a float), and connectors start at 0.0.
    """
    from fmpy.ssp.simulation import simulate_ssp

    start, stop, step = default_experiment(ssp_path)
    return simulate_ssp(str(ssp_path), start_time=start, stop_time=stop if stop_time is None else stop_time,
                        step_size=step if step_size is None else step_size,
                        parameter_set=fmpy_parameter_set(ssp_path))


def run_libcosim(ssp_path: Path, stop_time: Optional[float] = None, system: Optional[System] = None):
    """libcosim (from_ssp_file) run of the archive; rows at every communication point from the start."""
    from .osp import run_execution

    from libcosimpy.CosimExecution import CosimExecution

    start, stop, step = default_experiment(ssp_path)
    execution = CosimExecution.from_ssp_file(str(ssp_path))
    return run_execution(execution, system or grip_force_system(), step, stop if stop_time is None else stop_time,
                         start_time=start)


def jacobi_depths(system: System) -> dict[str, int]:
    """Component -> number of connections on the longest path from a component without inputs.

    In a Jacobi master (FMPy's simulate_ssp, libcosim's fixed-step algorithm) every connection
    carries the value of the previous step, so a time-invariant component at depth d shows,
    at time t_k, what the project's Gauss-Seidel master shows at t_{k-d}, provided the inputs
    start at the values the master initialises with. The system must have no feedback.
    """
    if system.delayed_connections:
        raise ValueError("jacobi_depths needs a system without feedback connections")
    depth = {c.name: 0 for c in system.components}
    for component in system.components:
        for connection in system.connections:
            if connection.target.split(".")[0] == component.name:
                source = connection.source.split(".")[0]
                depth[component.name] = max(depth[component.name], depth[source] + 1)
    return depth


def jacobi_alignment(result, master, system: Optional[System] = None, first_index: int = 1) -> dict:
    """Column -> (tool values, the master's values at the equivalent point) for a Jacobi tool's result.

    ``result``: rows after every step of FMPy's simulate_ssp or of libcosim (row j is the state
    after step j, i.e. at master index k = first_index + j); ``master``: the project master's
    result (row k at t_k). A component at depth d (:func:`jacobi_depths`) is compared with
    master[k - d]. Rows with k - d < 1 are left out: they depend on how a tool initialises
    (FMPy's connectors start at 0.0; the plant's initial output is not exactly its state after
    one step at rest). Only columns present in both are returned.
    """
    import numpy as np

    depths = jacobi_depths(system or grip_force_system())
    aligned = {}
    for column in result.dtype.names[1:]:
        if column not in master.dtype.names:
            continue
        k = np.arange(len(result)) + first_index - depths[column.split(".")[0]]
        valid = (k >= 1) & (k < len(master))
        aligned[column] = (result[column][valid], master[column][k[valid]])
    return aligned


def main(argv=None) -> int:
    from . import runner

    parser = argparse.ArgumentParser(prog="python -m cosim.ssp", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    commands = parser.add_subparsers(dest="command", required=True)
    export = commands.add_parser("export", help="write the SSP archive of a scenario")
    runner.add_export_arguments(export, "default: artifacts/ssp/SCENARIO.ssp")
    run = commands.add_parser("run", help="simulate an SSP archive with FMPy or libcosim, write CSV")
    run.add_argument("ssp", type=Path)
    run.add_argument("--tool", choices=("fmpy", "libcosim"), default="fmpy")
    run.add_argument("--stop-time", type=float)
    run.add_argument("-o", "--output", type=Path, help="default: next to the archive, <name>_<tool>.csv")
    run.add_argument("--verbose", action="store_true", help="keep libcosim's debug log")
    args = parser.parse_args(argv)

    if args.command == "export":
        scenario, fmus = runner.export_inputs(args)
        out = args.output or runner.ARTIFACTS / "ssp" / f"{scenario.name}.ssp"
        print(f"wrote {export_ssp(scenario, fmus, out)}")
        return 0
    out = args.output or args.ssp.with_name(f"{args.ssp.stem}_{args.tool}.csv")
    simulate = run_fmpy if args.tool == "fmpy" else run_libcosim
    return runner.run_to_csv(args.tool, lambda: simulate(args.ssp, args.stop_time), out, args.verbose)


if __name__ == "__main__":
    sys.exit(main())
