"""Build one FMU of this project: pythonfmu build, documentation, target note, native loading.

Every FMU ships the stdlib-only ``gripforce`` package in its resources, a documentation/
folder generated from its variable table and a REQUIREMENTS.txt stating what the target
machine needs; its binary is patched so hosts that are not Python processes can load it.
"""

from __future__ import annotations

import shutil
import sys
import tempfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Optional

from pythonfmu.builder import FmuBuilder

from gripforce import __version__ as CORE_VERSION
from gripforce.fmi_slave import CORE_VERSION_FILE
from gripforce.fmi_variables import Variable

from .documentation import write_documentation_folder
from .native_loading import make_loadable_outside_python, target_requirements

FMU_SRC = Path(__file__).resolve().parents[1]
CORE_PACKAGE = FMU_SRC / "gripforce"
MODELS_PACKAGE = FMU_SRC.parent / "models"
SHIPPED_MODELS_NAME = "gripforce_models"
"""Name of the models package inside an FMU (a unique name: a host may have its own ``models``)."""
BUILD_TIME_ONLY_MODELS = {"design.py"}
"""Modules of ``models`` that need numpy/python-control and never ship inside an FMU."""


@dataclass
class FmuSpec:
    """What to build: the slave script, its variable table and its documentation text."""

    script: Path
    title: str
    intro: list[str]
    table: list[Variable]
    ships_models: bool = False
    """Also ship the stdlib-only run-time modules of ``models`` as ``gripforce_models``."""
    extra_resources: dict[str, str] = field(default_factory=dict)
    """More files for resources/: name -> text (e.g. a design computed at build time)."""
    resource_builder: Optional[Callable[[Path], list[Path]]] = None
    """Writes more files for resources/ into the folder it is given and returns their paths
    (e.g. compiled kernels)."""


def build(spec: FmuSpec, dest_dir: Path) -> Path:
    """Build ``spec`` into ``dest_dir``/<modelIdentifier>.fmu and return its path."""
    dest_dir.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix="gripforce_build_") as tmp:
        tmp = Path(tmp)
        docs = write_documentation_folder(tmp / "documentation", spec.title, spec.intro, spec.table)
        note = tmp / "REQUIREMENTS.txt"
        note.write_text(target_requirements() + "\n")
        version = tmp / CORE_VERSION_FILE
        version.write_text(CORE_VERSION + "\n")
        project_files = [CORE_PACKAGE, note, version]
        if spec.ships_models:
            project_files.append(_runtime_models(tmp / SHIPPED_MODELS_NAME))
        for name, text in spec.extra_resources.items():
            (tmp / name).write_text(text)
            project_files.append(tmp / name)
        if spec.resource_builder is not None:
            built = tmp / "built_resources"
            built.mkdir()
            project_files += spec.resource_builder(built)
        sys.path.insert(0, str(tmp))
        _forget_shipped_models()
        try:
            fmu = FmuBuilder.build_FMU(
                spec.script, dest=dest_dir, project_files=project_files,
                documentation_folder=docs, canGetAndSetFMUstate=True, canSerializeFMUstate=True,
                needsExecutionTool=True, canHandleVariableCommunicationStepSize=True)
        finally:
            sys.path.remove(str(tmp))
            _forget_shipped_models()
    make_loadable_outside_python(Path(fmu))
    return Path(fmu)


def _runtime_models(folder: Path) -> Path:
    folder.mkdir()
    for module in sorted(MODELS_PACKAGE.glob("*.py")):
        if module.name not in BUILD_TIME_ONLY_MODELS:
            shutil.copy2(module, folder / module.name)
    return folder


def _forget_shipped_models():
    """Drop ``gripforce_models`` imported from an earlier build's (deleted) temporary folder."""
    for name in [m for m in sys.modules if m == SHIPPED_MODELS_NAME or m.startswith(SHIPPED_MODELS_NAME + ".")]:
        del sys.modules[name]
