"""Co-simulation, validation and offline tools around the project's FMUs."""
