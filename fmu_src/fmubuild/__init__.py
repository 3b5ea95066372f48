"""Build helpers for the project FMUs."""
