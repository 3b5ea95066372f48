"""The co-simulated system: components (in stepping order) and connections.

One description serves the project's master, the SSP export and the OSP export.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Component:
    name: str
    """Instance name, e.g. 'plant'."""
    model: str
    """FMU model identifier, e.g. 'GripForcePlant'."""


@dataclass(frozen=True)
class Connection:
    source: str
    """'<component>.<output>'"""
    target: str
    """'<component>.<input>'"""


@dataclass(frozen=True)
class System:
    components: tuple[Component, ...]
    connections: tuple[Connection, ...]

    def order(self, name: str) -> int:
        return [c.name for c in self.components].index(name)

    @property
    def delayed_connections(self) -> tuple[Connection, ...]:
        """Connections from a component that steps later: they carry the previous step's value."""
        return tuple(c for c in self.connections
                     if self.order(c.source.split(".")[0]) >= self.order(c.target.split(".")[0]))


def grip_force_system() -> System:
    """Load profile -> plant (drive trains, arm statics) -> estimator; no feedback, so no delay."""
    joints = (1, 2, 3)
    connections = [Connection(f"load.{c}", f"plant.{c}") for c in ("F_x", "F_y", "M_z")]
    connections += [Connection(f"plant.{s}[{i}]", f"estimator.{s}[{i}]") for s in ("q", "qd", "I") for i in joints]
    connections.append(Connection("plant.I_jaw", "estimator.I_jaw"))
    return System(
        components=(Component("load", "GripForceLoad"), Component("plant", "GripForcePlant"),
                    Component("estimator", "GripForceEstimator")),
        connections=tuple(connections),
    )
