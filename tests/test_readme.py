"""The README's generated figures are what the commands print now (one source of truth)."""

from __future__ import annotations

from pathlib import Path

from cosim import report

README = Path(__file__).resolve().parents[1] / "README.md"


def test_readme_reference_table_is_the_validation_output(built_fmus):
    block = report.readme_block("validation-table", report.validation_block(built_fmus))
    assert block in README.read_text(), "stale: run `python -m cosim.report --readme`"


def test_readme_accuracy_table_is_what_the_scenarios_give(built_fmus):
    block = report.readme_block("accuracy-table", report.accuracy_table(report.run_all(built_fmus)))
    assert block in README.read_text(), "stale: run `python -m cosim.report --readme`"
