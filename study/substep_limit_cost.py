"""How long the plant's largest allowed communication step takes: h = 1e4 s
with max_step = 1e-3 s is exactly 10^7 RK4 sub-steps, the most one
fmi2DoStep attempts (crates/flexjoint-dynamics/src/physics/integrator.rs, MAX_SUBSTEPS). Prints the
process CPU time and the wall time of each of three runs through fmpy's
FMU2Slave, for the figure of docs/USING.md. A measurement, not a test.

Usage: .venv/bin/python -m study.substep_limit_cost [path to FlexibleJoint.fmu]
"""
from __future__ import annotations

import os
import shutil
import statistics
import sys
import time

from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

STEP_S = 1e4
MAX_STEP_S = 1e-3  # the plant's default max_step


def main(fmu: str = "dist/FlexibleJoint.fmu", runs: int = 3) -> None:
    description = read_model_description(fmu)
    vr = {v.name: v.valueReference for v in description.modelVariables}
    directory = extract(fmu)
    cpu, wall = [], []
    try:
        for run in range(runs):
            slave = FMU2Slave(guid=description.guid, unzipDirectory=directory, modelIdentifier="FlexibleJoint",
                              instanceName=f"run{run}")
            slave.instantiate()
            slave.setupExperiment(startTime=0.0)
            slave.enterInitializationMode()
            slave.setReal([vr["q1"], vr["dq1"], vr["q2"], vr["dq2"], vr["max_step"]], [0.3, 0.5, 0.3, 0.5, MAX_STEP_S])
            slave.exitInitializationMode()
            cpu_start, wall_start = time.process_time(), time.perf_counter()
            slave.doStep(0.0, STEP_S)  # raises unless fmi2OK
            cpu.append(time.process_time() - cpu_start)
            wall.append(time.perf_counter() - wall_start)
            slave.terminate()
            slave.freeInstance()
            print(f"run {run}: {cpu[-1]:.3f} s CPU, {wall[-1]:.3f} s wall")
    finally:
        shutil.rmtree(directory, ignore_errors=True)
    print(f"10^7 sub-steps in one fmi2DoStep: median {statistics.median(cpu):.2f} s CPU, "
          f"{statistics.median(wall):.2f} s wall (load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} CPUs)")


if __name__ == "__main__":
    main(*sys.argv[1:2])
