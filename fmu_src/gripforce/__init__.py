"""Grip-force estimator core: stdlib-only, shipped inside every FMU of this project.

The equations follow the paper "Gripping force estimation for an ROV robotic arm in intensive
aquaculture" (Eqs. 1-31); see ``estimator`` for the chain and ``kinematics`` for the arm.
"""

__version__ = "0.1.0"

# Every FMU of a process shares this one imported package, and hosts delete the folder an FMU was
# extracted to (FMPy's simulate_fmu, libcosim): import every stdlib-only module now, so that a
# later FMU never needs the first FMU's directory. ``fmi_slave`` (pythonfmu) is imported by every
# FMU script itself. tests/test_shared_packages.py checks that nothing is left out.
from . import (  # noqa: E402,F401
    arm_config,
    backend,
    estimator,
    estimator_variables,
    field_docs,
    fmi_variables,
    kinematics,
    linalg,
    native_kernel,
    status,
)
