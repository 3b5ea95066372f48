"""OSP: the OSP-IS sidecars, OspSystemStructure.xml, and the system run in libcosim (libcosimpy).

libcosim's fixed-step algorithm is Jacobi-style like FMPy's simulate_ssp, but it propagates
initial values and keeps time in integer nanoseconds. Its result must be *exactly* the
master's delayed by one step per connection when the master runs on libcosim's time points
(t_k = k * 1e6 ns / 1e9), apart from the estimator's STEP_SIZE_CHANGED flag: libcosim passes
h_k = t_k+1 - t_k, which differs from 0.001 in the last bit for 50 of 600 steps.
"""

from __future__ import annotations

import copy

import numpy as np
import pytest
from fmpy import read_model_description
from lxml import etree

from cosim import osp, ssp
from cosim.system import grip_force_system
from interop_support import detach_from_rest, libcosim_points, max_slope, run_master, ulp

STEP_SIZE_CHANGED = 32


@pytest.fixture(scope="module")
def libcosim():
    """libcosimpy (libcosim and the OspSystemStructure XSD it embeds), quiet; skip without it."""
    pytest.importorskip("libcosimpy", reason="libcosimpy is not installed (pyproject: libcosimpy>=0.0.6)")
    osp.quiet_libcosim()


@pytest.fixture(scope="module")
def scenario():
    return detach_from_rest()


@pytest.fixture(scope="module")
def tables():
    return ssp.variable_tables()


@pytest.fixture(scope="module")
def descriptions(built_fmus):
    return {model: read_model_description(str(path)) for model, path in built_fmus.items()}


@pytest.fixture(scope="module")
def osp_folder(libcosim, tmp_path_factory, built_fmus, scenario):
    return osp.export_osp(scenario, built_fmus, tmp_path_factory.mktemp("osp") / scenario.name)


@pytest.fixture(scope="module")
def libcosim_osp(osp_folder):
    return osp.run_osp(osp_folder)


@pytest.fixture(scope="module")
def libcosim_ssp(libcosim, tmp_path_factory, built_fmus, scenario):
    archive = ssp.export_ssp(scenario, built_fmus, tmp_path_factory.mktemp("ssp_lc") / f"{scenario.name}.ssp")
    return ssp.run_libcosim(archive)


def test_variable_tables_are_the_build_tables(tables):
    from fmubuild.specs import fmu_specs

    assert {m: [v.name for v in t] for m, t in tables.items()} == \
        {m: [v.name for v in s.table] for m, s in fmu_specs().items()}


def test_sidecars_reference_existing_variables_with_their_units(tables, descriptions):
    for model, table in tables.items():
        xml = osp.sidecar_xml(table)
        assert osp.check_sidecar(xml, descriptions[model]) == [], model
        root = etree.fromstring(xml)
        variables = {v.name: v for v in descriptions[model].modelVariables}
        md_units = {u.name for u in descriptions[model].unitDefinitions}
        grouped = {v.name: v.group for v in table if v.group and v.causality in ("input", "output")}
        seen = set()
        for group in root.find(f"{{{osp.OSP_MD_NS}}}VariableGroups"):
            kind = etree.QName(group).localname
            refs = group.findall(f"{{{osp.OSP_MD_NS}}}Variable")
            assert 1 <= len(refs) <= 3
            for ref in refs:
                name = ref.get("ref")
                assert name in variables, name
                assert ref.get("unit") == variables[name].unit and ref.get("unit") in md_units, name
                assert osp.GROUP_TYPES[grouped[name]] == kind, name
                seen.add(name)
        assert seen == set(grouped), model  # every grouped input/output is in exactly one group


def test_plant_and_estimator_groups_match_for_connections(tables):
    groups = {m: {g.name: g for g in osp.variable_groups(t)} for m, t in tables.items()}
    plant, estimator = groups["GripForcePlant"], groups["GripForceEstimator"]
    for name, kind in (("q", "AngularDisplacement"), ("qd", "AngularVelocity"), ("I", "Current")):
        assert plant[name].type == estimator[name].type == kind
        assert [v.name for v in plant[name].variables] == [v.name for v in estimator[name].variables] == \
            [f"{name}[{i}]" for i in (1, 2, 3)]
        assert plant[name].causality == "output" and estimator[name].causality == "input"
    assert [v.name for v in groups["GripForceLoad"]["F"].variables] == ["F_x", "F_y"]
    assert osp.group_connections(grip_force_system(), tables) == [
        ("load", "F", "plant", "F"), ("load", "M", "plant", "M"), ("plant", "q", "estimator", "q"),
        ("plant", "qd", "estimator", "qd"), ("plant", "I", "estimator", "I"),
        ("plant", "I_jaw", "estimator", "I_jaw")]


def _mutate(xml: bytes, change) -> bytes:
    root = etree.fromstring(xml)
    change(root, lambda path: root.find(path.replace("osp:", f"{{{osp.OSP_MD_NS}}}")))
    return etree.tostring(root)


def _set(path, attribute, value):
    return lambda root, find: find(path).set(attribute, value)


def _remove(path):
    return lambda root, find: find(path).getparent().remove(find(path))


def _add_fourth(root, find):
    group = find("osp:VariableGroups/osp:Torque[@name='tau']")
    group.append(copy.deepcopy(group[0]))


def _swap_first_groups(root, find):
    groups = find("osp:VariableGroups")
    groups.insert(0, groups[-1])


def _mix_causality(root, find):
    group = find("osp:VariableGroups/osp:Force[@name='F']")
    group.append(etree.Element(f"{{{osp.OSP_MD_NS}}}Variable", ref="W", unit="N"))
    # F (estimator output) with the input I_jaw: also a unit/dimension error
    group.append(etree.Element(f"{{{osp.OSP_MD_NS}}}Variable", ref="I_jaw", unit="A"))


@pytest.mark.parametrize("change, message", [
    (_set("osp:VariableGroups/osp:Force[@name='F']/osp:Variable", "unit", "A"), "unit 'A' here"),
    (_set("osp:VariableGroups/osp:Force[@name='F']/osp:Variable", "ref", "F_z"), "not in the modelDescription"),
    (_set("osp:UnitDefinitions/osp:Unit[@name='N']/osp:BaseUnit", "s", "-1"), "in the modelDescription"),
    (_add_fourth, "1 to 3"),
    (_remove("osp:VariableGroups"), "segfaults without VariableGroups"),
    (_swap_first_groups, "out of the schema's order"),
    (_mix_causality, "mixes causalities"),
    (lambda root, find: root.set("version", "0.1"), "version"),
])
def test_check_sidecar_rejects_broken_sidecars(descriptions, tables, change, message):
    good = osp.sidecar_xml(tables["GripForceEstimator"])
    problems = osp.check_sidecar(_mutate(good, change), descriptions["GripForceEstimator"])
    assert any(message in p for p in problems), problems


def test_check_sidecar_rejects_malformed_xml_and_a_wrong_dimension(descriptions, tables):
    good = osp.sidecar_xml(tables["GripForcePlant"])
    assert "not well-formed" in osp.check_sidecar(good[:-40], descriptions["GripForcePlant"])[0]
    # A unit that exists in the modelDescription but is not an angular velocity.
    wrong = good.replace(b'<Variable ref="qd[1]" unit="rad/s"/>', b'<Variable ref="qd[1]"/>').replace(
        b"<AngularVelocity name=\"qd\">", b"<Voltage name=\"qd\">").replace(b"</AngularVelocity>", b"</Voltage>")
    problems = osp.check_sidecar(wrong, descriptions["GripForcePlant"])
    assert any("has dimension" in p for p in problems), problems


def test_exported_folder_is_valid(osp_folder, descriptions):
    assert osp.check_system_structure(osp_folder, grip_force_system()) == []
    for model, description in descriptions.items():
        assert (osp_folder / f"{description.modelName}{osp.SIDECAR_SUFFIX}").exists()
        assert (osp_folder / f"{model}.fmu").exists()
    root = etree.parse(str(osp_folder / osp.SYSTEM_STRUCTURE)).getroot()
    q = f"{{{osp.OSP_SS_NS}}}"
    assert root.get("version") == "0.1" and root.findtext(f"{q}Algorithm") == "fixedStep"
    assert [s.get("name") for s in root.iter(f"{q}Simulator")] == ["load", "plant", "estimator"]
    values = {(s.get("name"), v.get("variable")): v[0] for s in root.iter(f"{q}Simulator")
              for v in s.iter(f"{q}InitialValue")}
    assert values[("plant", "self_weight")].tag == f"{q}Boolean"
    assert values[("load", "profile")].get("value") == "2"
    assert float(values[("load", "detach_pull.t_free")].get("value")) == 0.4


def test_check_system_structure_catches_xsd_and_name_errors(osp_folder, tmp_path):
    import shutil

    broken = tmp_path / "broken"
    shutil.copytree(osp_folder, broken)
    path = broken / osp.SYSTEM_STRUCTURE
    text = path.read_text()
    path.write_text(text.replace('<VariableGroup simulator="plant" name="qd"/>',
                                 '<VariableGroup simulator="plant" name="qdot"/>')
                    .replace("<Algorithm>fixedStep</Algorithm>", "<Algorithm>fixedStep</Algorithm><Bogus/>"))
    problems = osp.check_system_structure(broken, grip_force_system())
    assert any("Bogus" in p for p in problems), problems           # the XSD libcosim embeds
    assert any("no variable group 'qdot'" in p for p in problems), problems
    assert any("connections differ" in p for p in problems), problems


def test_libcosim_osp_and_ssp_agree_exactly(libcosim_osp, libcosim_ssp):
    assert libcosim_osp.dtype.names == libcosim_ssp.dtype.names
    for column in libcosim_osp.dtype.names:
        assert np.array_equal(libcosim_osp[column], libcosim_ssp[column]), column


def test_libcosim_is_the_master_delayed_one_step_per_connection(libcosim_osp, built_fmus, scenario):
    h = scenario.step_size
    n = len(libcosim_osp)
    assert n == 600 and libcosim_osp["time"][0] == pytest.approx(h, abs=1e-15)
    on_libcosim_grid = run_master(built_fmus, scenario, libcosim_points(n, h))
    aligned = ssp.jacobi_alignment(libcosim_osp, on_libcosim_grid)
    assert len(aligned) == 48
    for column, (tool, expected) in aligned.items():
        if column == "estimator.status":
            flags = np.bitwise_or.reduce(tool ^ expected)
            assert flags in (0, STEP_SIZE_CHANGED)  # the only difference: which step's h the flag saw
            tool, expected = tool & ~STEP_SIZE_CHANGED, expected & ~STEP_SIZE_CHANGED
        assert np.array_equal(tool, expected), column
    steps = np.array([h_k for _, h_k in libcosim_points(n, h)])
    flagged = (libcosim_osp["estimator.status"] & STEP_SIZE_CHANGED) != 0
    # libcosim's nanosecond clock jitters the step by an ulp; the estimator's relative tolerance
    # (status.STEP_SIZE_TOLERANCE) keeps that from counting as a step-size change.
    assert np.count_nonzero(steps != h) > 0 and np.count_nonzero(flagged) == 0


def test_libcosim_against_the_master_on_its_own_grid(libcosim_osp, built_fmus, scenario):
    """Tolerance: the load slope times libcosim's time rounding (rigorous for the load); 1e-9 downstream.

    libcosim's t_k = k 1e6 / 1e9 differs from the master's k * 0.001 by at most an ulp; the load is
    piecewise linear, so |dF| <= max|dF/dt| |dt|. Downstream the plant filters that (the exact test
    above shows nothing else differs); 1e-9 relative is a hundredfold margin over the measured 1e-12.
    """
    h = scenario.step_size
    master = run_master(built_fmus, scenario)
    n = len(libcosim_osp)
    libcosim_end = np.array([t + h_k for t, h_k in libcosim_points(n, h)])
    dt = np.max(np.abs(libcosim_end - (np.arange(n) + 1) * h))
    assert dt <= 2 * ulp(scenario.stop_time)
    aligned = ssp.jacobi_alignment(libcosim_osp, master)
    for column, (tool, expected) in aligned.items():
        if tool.dtype != np.float64:                      # Integer and Boolean outputs: equal
            if column == "estimator.status":
                tool = tool & ~STEP_SIZE_CHANGED
            assert np.array_equal(tool, expected), column
            continue
        if column.startswith("load."):
            bound = max_slope(master[column], h) * dt + 8 * ulp(np.max(np.abs(expected)))
        else:
            bound = 1e-9 * (1.0 + np.max(np.abs(expected)))
        assert np.max(np.abs(tool - expected)) <= bound, column


def test_cli_export_validate_run(libcosim, tmp_path, built_fmus):
    artifacts = next(iter(built_fmus.values())).parent
    folder = tmp_path / "paper_static"
    assert osp.main(["export", "paper_static", "-o", str(folder), "--stop-time", "0.005",
                     "--artifacts", str(artifacts), "--variable-connections"]) == 0
    assert b"<VariableConnection>" in (folder / osp.SYSTEM_STRUCTURE).read_bytes()
    assert osp.main(["validate", str(folder)]) == 0
    assert osp.main(["run", str(folder), "-o", str(tmp_path / "lc.csv")]) == 0
    lines = (tmp_path / "lc.csv").read_text().splitlines()
    assert len(lines) == 6 and lines[1].startswith("0.001,")
