"""Build one FMU of this project: pythonfmu build, documentation, target note, native loading.

Every FMU ships the stdlib-only ``gripforce`` package in its resources, a documentation/
folder generated from its variable table and a REQUIREMENTS.txt stating what the target
machine needs; its binary is patched so hosts that are not Python processes can load it.
"""

from __future__ import annotations

import tempfile
from dataclasses import dataclass, field
from pathlib import Path

from pythonfmu.builder import FmuBuilder

from gripforce.fmi_variables import Variable

from .documentation import write_documentation_folder
from .native_loading import make_loadable_outside_python, target_requirements

FMU_SRC = Path(__file__).resolve().parents[1]
CORE_PACKAGE = FMU_SRC / "gripforce"


@dataclass
class FmuSpec:
    """What to build: the slave script, its variable table and its documentation text."""

    script: Path
    title: str
    intro: list[str]
    table: list[Variable]
    extra_project_files: list[Path] = field(default_factory=list)


def build(spec: FmuSpec, dest_dir: Path) -> Path:
    """Build ``spec`` into ``dest_dir``/<modelIdentifier>.fmu and return its path."""
    dest_dir.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix="gripforce_build_") as tmp:
        tmp = Path(tmp)
        docs = write_documentation_folder(tmp / "documentation", spec.title, spec.intro, spec.table)
        note = tmp / "REQUIREMENTS.txt"
        note.write_text(target_requirements() + "\n")
        fmu = FmuBuilder.build_FMU(
            spec.script, dest=dest_dir, project_files=[CORE_PACKAGE, note, *spec.extra_project_files],
            documentation_folder=docs, canGetAndSetFMUstate=True, canSerializeFMUstate=True,
            needsExecutionTool=True, canHandleVariableCommunicationStepSize=True)
    make_loadable_outside_python(Path(fmu))
    return Path(fmu)
