"""Each FMU survives being simulated again after its first extraction folder was deleted.

FMPy's simulate_fmu (like libcosim) deletes the folder it extracted an FMU to, and pythonfmu
re-imports the FMU script at every instantiation; an import that then fails crashes the host
(a segfault inside fmi2Instantiate). Runs in a subprocess so a crash fails the test, not the run.
"""

from __future__ import annotations

import subprocess
import sys
import textwrap

import pytest

SCRIPT = textwrap.dedent("""
    import sys
    from fmpy import simulate_fmu
    for round in range(3):
        result = simulate_fmu(sys.argv[1], stop_time=0.005, output_interval=0.001)
        assert len(result) == 6, len(result)
    print("ok")
""")


@pytest.mark.parametrize("model", ["GripForceEstimator", "GripForceLoad", "GripForcePlant"])
def test_simulating_three_times_in_one_process(built_fmus, model):
    run = subprocess.run([sys.executable, "-c", SCRIPT, str(built_fmus[model])], capture_output=True, text=True,
                         timeout=300)
    assert run.returncode == 0, run.stderr[-2000:]
    assert run.stdout.strip().endswith("ok")
