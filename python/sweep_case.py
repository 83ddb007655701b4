"""One case of a sweep (python/sweep.py), run where a Dask worker runs it.

Each worker process extracts and instantiates the FMU once, on its first case, and keeps the
instance in this module; every later case starts with fmi2Reset. The FMU travels as bytes (the
client scatters them to every worker once), so a worker on another machine needs no shared file
system, only this module (the client uploads it).
"""

import hashlib
import math
import tempfile
from ctypes import byref

import numpy as np
from fmpy import calloc, extract, free, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import (
    FMU2Slave,
    fmi2CallbackAllocateMemoryTYPE,
    fmi2CallbackFreeMemoryTYPE,
    fmi2CallbackFunctions,
    fmi2CallbackLoggerTYPE,
    fmi2Error,
)
from fmpy.logging import addLoggerProxy

# The communication step: the one python/bench.py and docs/performance.md measure, and the FMU's
# solver_step default, so each doStep is one RK4 step.
STEP = 0.1
RECORDED = ["depth", "pitch", "power", "cable_tension_top"]
# fmi2Status values by name, for the status column (FMPy raises for anything above fmi2Warning).
STATUS_NAMES = {1: "fmi2Warning", 2: "fmi2Discard", 3: "fmi2Error", 4: "fmi2Fatal", 5: "fmi2Pending"}

# What the FMU logged at fmi2Error or worse since the case began; module-level like the callback
# itself, since FMPy's native logger proxy keeps one Python logger per process.
_ERRORS: list[str] = []


def _capture(_env, _instance, status, category, message):
    if status >= fmi2Error:
        text = message.decode("utf-8", "replace") if message is not None else ""
        _ERRORS.append(f"[{category.decode('utf-8', 'replace') if category else ''}] {text}")


# Module-level so that ctypes never frees the function pointers while the FMU may still call them.
_LOGGER = fmi2CallbackLoggerTYPE(_capture)
_CALLOC = fmi2CallbackAllocateMemoryTYPE(calloc)
_FREE = fmi2CallbackFreeMemoryTYPE(free)


class _Loaded:
    """The extracted FMU of one build and this process's instance of it."""

    def __init__(self, fmu_bytes):
        self.digest = hashlib.sha256(fmu_bytes).hexdigest()
        # Kept for the life of the process: the loaded library lives in it.
        self.directory = tempfile.TemporaryDirectory(prefix="sweep_fmu_")
        archive = f"{self.directory.name}/DualRotorOCT.fmu"
        with open(archive, "wb") as file:
            file.write(fmu_bytes)
        self.unzipdir = extract(archive, unzipdir=f"{self.directory.name}/unzipped")
        self.model_description = read_model_description(self.unzipdir)
        self.variables = {v.name: v for v in self.model_description.modelVariables}
        self.slave = None
        self.fresh = False

    def instance(self):
        """The instance, reset unless it was just made."""
        if self.slave is None:
            self.slave = FMU2Slave(
                guid=self.model_description.guid,
                unzipDirectory=self.unzipdir,
                modelIdentifier=self.model_description.coSimulation.modelIdentifier,
                instanceName="sweep",
            )
            callbacks = fmi2CallbackFunctions()
            callbacks.logger, callbacks.allocateMemory, callbacks.freeMemory = _LOGGER, _CALLOC, _FREE
            addLoggerProxy(byref(callbacks))
            self.slave.instantiate(loggingOn=True, callbacks=callbacks)
            self.fresh = True
        elif not self.fresh:
            self.slave.reset()
        self.fresh = False
        return self.slave

    def discard(self):
        """Frees an instance a failure left in an unknown state; the next case makes a new one."""
        if self.slave is not None:
            try:
                self.slave.freeInstance()
            except Exception:  # noqa: BLE001 - it is being thrown away whatever it says
                pass
        self.slave = None


# This worker process's FMU: loaded by its first case, replaced only if a client sends another build.
_FMU: _Loaded | None = None
# How many FMUs this process extracted: sweep.py reports it per worker, to show each did so once.
_EXTRACTIONS = 0


def extractions():
    return _EXTRACTIONS


def _loaded(fmu_bytes):
    global _FMU, _EXTRACTIONS
    if _FMU is None or _FMU.digest != hashlib.sha256(fmu_bytes).hexdigest():
        if _FMU is not None:
            _FMU.discard()
        _FMU = _Loaded(fmu_bytes)
        _EXTRACTIONS += 1
    return _FMU


def _set(slave, variable, value):
    ref = [variable.valueReference]
    if variable.type == "Real":
        slave.setReal(ref, [float(value)])
    elif variable.type in ("Integer", "Enumeration"):
        slave.setInteger(ref, [int(value)])
    elif variable.type == "Boolean":
        slave.setBoolean(ref, [bool(value)])
    else:
        raise ValueError(f"{variable.name}: cannot set a {variable.type}")


def simulate(slave, variables, start_values, duration):
    """Runs one case on an instantiated or reset slave; returns rows (time, *RECORDED) at t = 0 and
    after each step.

    Communication points are i * STEP and each step the difference of two of them, as FMPy's
    simulate_fmu does, so a case matches simulate_fmu's run to round-off.
    """
    n = round(duration / STEP)
    refs = [variables[name].valueReference for name in RECORDED]
    slave.setupExperiment(startTime=0.0)
    for name, value in start_values.items():
        _set(slave, variables[name], value)
    slave.enterInitializationMode()
    slave.exitInitializationMode()
    samples = np.empty((n + 1, len(RECORDED) + 1))
    samples[0] = [0.0, *slave.getReal(refs)]
    for i in range(n):
        t, t_next = i * STEP, (i + 1) * STEP
        slave.doStep(currentCommunicationPoint=t, communicationStepSize=t_next - t)
        samples[i + 1] = [t_next, *slave.getReal(refs)]
    slave.terminate()
    return samples


def summarize(samples):
    """The per-case columns of results.* from the samples of every step (t = 0 included)."""
    _, depth, pitch, power, tension = samples.T
    return {
        "final_depth": float(depth[-1]),
        "final_pitch": float(pitch[-1]),
        "mean_power": float(power.mean()),
        "std_power": float(power.std()),
        "max_tension": float(tension.max()),
    }


def run_case(fmu_bytes, start_values, duration, output_interval):
    """Runs one case; returns (summary columns, time series at output_interval or None).

    A failing FMI call ends the case with its status name and what the FMU logged (else FMPy's
    exception text); the sweep records it and goes on.
    """
    if not math.isclose(round(duration / STEP) * STEP, duration):
        raise ValueError(f"duration {duration} s is not a multiple of the {STEP} s step")
    every = round(output_interval / STEP)
    fmu = _loaded(fmu_bytes)
    _ERRORS.clear()
    try:
        samples = simulate(fmu.instance(), fmu.variables, start_values, duration)
    except FMICallException as failure:
        fmu.discard()
        message = " | ".join(_ERRORS) or str(failure)
        return {"status": STATUS_NAMES.get(failure.status, str(failure.status)), "message": message}, None
    summary = summarize(samples) | {"status": "ok", "message": ""}
    return summary, samples[::every]
