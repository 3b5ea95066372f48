"""Grip-force estimator core: stdlib-only, shipped inside every FMU of this project.

The equations follow the paper "Gripping force estimation for an ROV robotic arm in intensive
aquaculture" (Eqs. 1-31); see ``estimator`` for the chain and ``kinematics`` for the arm.
"""

__version__ = "0.1.0"
