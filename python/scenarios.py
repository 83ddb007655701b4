"""The reference scenarios of tests/reference/scenarios.toml, run through the packaged FMU.

python/reference.py writes their outputs to tests/reference/<name>_out.csv and
python/tests/test_reference.py compares a fresh run against those files. Both run them here, with
the same master loop: fixed communication steps t = i * step_size (no accumulated rounding), input
steps applied before the doStep that starts at their time, every Real output read at t = 0 and
every output_interval.
"""

import pathlib
import tempfile
import tomllib

from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

ROOT = pathlib.Path(__file__).resolve().parents[1]
REFERENCE_DIR = ROOT / "tests" / "reference"
SCENARIOS_FILE = REFERENCE_DIR / "scenarios.toml"


def load(path=SCENARIOS_FILE):
    """The scenarios by name, in file order."""
    with open(path, "rb") as file:
        return tomllib.load(file)


def csv_path(name):
    return REFERENCE_DIR / f"{name}_out.csv"


def _steps(interval, step_size, what):
    """`interval` as a whole number of communication steps."""
    n = round(interval / step_size)
    if abs(n * step_size - interval) > 1e-9 * max(1.0, interval):
        raise ValueError(f"{what} {interval} is not a multiple of step_size {step_size}")
    return n


def set_value(slave, variable, value):
    """Sets `variable` (a model description's) to `value` with the setter of its type."""
    ref = [variable.valueReference]
    if variable.type == "Real":
        slave.setReal(ref, [float(value)])
    elif variable.type == "Integer":
        slave.setInteger(ref, [int(value)])
    elif variable.type == "Boolean":
        slave.setBoolean(ref, [bool(value)])
    elif variable.type == "String":
        slave.setString(ref, [str(value)])
    else:
        raise ValueError(f"{variable.name}: a {variable.type} cannot be set by a scenario")


def run(fmu_path, scenario, instance_name="reference"):
    """Runs one scenario; returns (the recorded names, time first, and the rows of values)."""
    with tempfile.TemporaryDirectory(prefix="reference_") as tmp:
        unzipdir = extract(str(fmu_path), unzipdir=tmp)
        md = read_model_description(unzipdir)
        variables = {v.name: v for v in md.modelVariables}
        outputs = [v for v in md.modelVariables if v.causality == "output" and v.type == "Real"]
        refs = [v.valueReference for v in outputs]
        h = scenario["step_size"]
        n = _steps(scenario["stop_time"], h, "stop_time")
        every = _steps(scenario["output_interval"], h, "output_interval")
        if n < 1 or every < 1:
            raise ValueError("stop_time and output_interval must be at least one step_size")
        steps = {}
        for step in scenario.get("steps", []):
            steps.setdefault(_steps(step["time"], h, "a step's time"), []).append(step["set"])

        slave = FMU2Slave(
            guid=md.guid,
            unzipDirectory=unzipdir,
            modelIdentifier=md.coSimulation.modelIdentifier,
            instanceName=instance_name,
        )
        slave.instantiate()
        try:
            slave.setupExperiment(startTime=0.0, stopTime=scenario["stop_time"])
            for name, value in scenario.get("start", {}).items():
                set_value(slave, variables[name], value)
            slave.enterInitializationMode()
            slave.exitInitializationMode()
            rows = [[0.0] + list(slave.getReal(refs))]
            for i in range(n):
                for values in steps.get(i, []):
                    for name, value in values.items():
                        set_value(slave, variables[name], value)
                slave.doStep(currentCommunicationPoint=i * h, communicationStepSize=h)
                if (i + 1) % every == 0:
                    rows.append([(i + 1) * h] + list(slave.getReal(refs)))
            slave.terminate()
        finally:
            slave.freeInstance()
    return ["time"] + [v.name for v in outputs], rows


def write_csv(path, names, rows):
    """Every value with repr's 17 significant digits, so that the file holds the doubles exactly."""
    with open(path, "w") as file:
        file.write(",".join(names) + "\n")
        for row in rows:
            file.write(",".join(repr(float(x)) for x in row) + "\n")


def read_csv(path):
    """(names, rows) of a file write_csv wrote."""
    with open(path) as file:
        names = file.readline().strip().split(",")
        rows = [[float(x) for x in line.split(",")] for line in file if line.strip()]
    return names, rows
