"""Scenarios: TOML files naming the load profile, parameters, step size and duration.

    description = "..."
    load_profile = "paper_static_100N"     # a name of models.loads.LOAD_PROFILES
    stop_time = 2.0                        # [s]
    step_size = 0.001                      # [s], a multiple of the plant's internal step
    settle_time = 0.0                      # [s], start of the evaluation window
    estimator_matches_plant = true         # estimator parameters from the plant's design
    [mismatch]                             # optional factors on the matched estimator parameters
    k_t = 1.1
    [parameters]                           # "<component>.<variable>" = value
    "plant.self_weight" = false

A parameter given by the user (``--set estimator.mu=0.6``) overrides the scenario's.
"""

from __future__ import annotations

import tomllib
from dataclasses import dataclass, field, replace
from pathlib import Path

from models.load_variables import PROFILE_CODES

SCENARIO_DIR = Path(__file__).resolve().parent / "scenarios"
DEFAULT_SCENARIO = "paper_static"
PROFILE_NUMBERS = {name: code for code, name in PROFILE_CODES.items()}


@dataclass(frozen=True)
class Scenario:
    name: str
    description: str
    load_profile: str
    stop_time: float
    step_size: float
    settle_time: float = 0.0
    estimator_matches_plant: bool = True
    mismatch: dict = field(default_factory=dict)
    parameters: dict = field(default_factory=dict)

    def with_overrides(self, overrides: dict) -> "Scenario":
        """Scenario with top-level fields ('stop_time') or parameters ('plant.squeeze_ref') replaced."""
        top = {k: v for k, v in overrides.items() if "." not in k}
        unknown = set(top) - {"stop_time", "step_size", "settle_time"}
        if unknown:
            raise KeyError(f"cannot override {sorted(unknown)}; use '<component>.<variable>' for parameters")
        parameters = {**self.parameters, **{k: v for k, v in overrides.items() if "." in k}}
        return replace(self, parameters=parameters, **top)


def scenario_path(name_or_path: str) -> Path:
    path = Path(name_or_path)
    if path.suffix == ".toml" and path.exists():
        return path
    candidate = SCENARIO_DIR / f"{name_or_path}.toml"
    if not candidate.exists():
        raise FileNotFoundError(f"no scenario {name_or_path!r}; known: {', '.join(list_scenarios())}")
    return candidate


def list_scenarios() -> list[str]:
    return sorted(p.stem for p in SCENARIO_DIR.glob("*.toml"))


def load_scenario(name_or_path: str) -> Scenario:
    path = scenario_path(name_or_path)
    data = tomllib.loads(path.read_text())
    profile = data.pop("load_profile")
    if profile not in PROFILE_NUMBERS:
        raise KeyError(f"{path.name}: unknown load_profile {profile!r}; known: {sorted(PROFILE_NUMBERS)}")
    known = {"description", "stop_time", "step_size", "settle_time", "estimator_matches_plant", "mismatch",
             "parameters"}
    unknown = set(data) - known
    if unknown:
        raise KeyError(f"{path.name}: unknown keys {sorted(unknown)}")
    return Scenario(name=path.stem, load_profile=profile, **data)


def load_scenario_until(name_or_path: str, stop_time: float | None) -> Scenario:
    """:func:`load_scenario`, run until ``stop_time`` [s] instead of its own when given."""
    scenario = load_scenario(name_or_path)
    return scenario if stop_time is None else scenario.with_overrides({"stop_time": stop_time})


def parse_assignment(text: str) -> tuple[str, object]:
    """'estimator.mu=0.6' -> ('estimator.mu', 0.6); true/false -> bool; integers stay int."""
    if "=" not in text:
        raise ValueError(f"expected NAME=VALUE, got {text!r}")
    name, raw = text.split("=", 1)
    raw = raw.strip()
    if raw.lower() in ("true", "false"):
        return name.strip(), raw.lower() == "true"
    try:
        return name.strip(), int(raw)
    except ValueError:
        return name.strip(), float(raw)
