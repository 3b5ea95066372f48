"""Plant-side models of the ROV arm test bench: drive trains, arm statics, jaw, loads.

Two layers (never mix them):

* run time, stdlib only (pure Python floats, ``math``): ``parameters``, ``friction``,
  ``arm_statics``, ``drivetrain``, ``hydrodynamics``, ``loads``. These are shipped inside an
  FMU whose Python has nothing but the standard library. They import only each other
  (relative imports) and ``gripforce``.
* build time / offline: ``design`` (python-control, numpy). It designs and discretises the
  linear parts and exports them as a plain JSON-able dict that ``drivetrain.DriveTrainPlant``
  steps with floats (see ``/work/shared/reference/fmi-tooling-facts.md``: python-control is too
  slow to step a model with).

This package file imports every run-time module and nothing else, so ``import models.drivetrain``
never pulls in numpy. Inside an FMU, shipped as ``gripforce_models``, the package is then complete
once imported: the FMUs of a process share it, and hosts delete the folder it was imported from.
"""

from . import (  # noqa: F401
    arm_statics,
    drivetrain,
    friction,
    hydrodynamics,
    load_variables,
    loads,
    parameters,
    plant_variables,
)
