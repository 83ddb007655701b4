"""One case of a sweep (python/sweep.py), run where a Dask worker runs it.

Each worker process extracts and instantiates the FMU once, on its first case, and keeps the
instance in this module; every later case starts with fmi2Reset. The FMU travels as bytes (the
client scatters them to every worker once), so a worker on another machine needs no shared file
system, only this module (the client uploads it).
"""

import hashlib
import logging
import math
import signal
import tempfile
from ctypes import byref, c_int

import numpy as np
from fmpy import calloc, extract, free, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import (
    FMU2Slave,
    fmi2CallbackAllocateMemoryTYPE,
    fmi2CallbackFreeMemoryTYPE,
    fmi2CallbackFunctions,
    fmi2CallbackLoggerTYPE,
    fmi2Warning,
)
from fmpy.logging import addLoggerProxy

# The communication step: the one python/bench.py and docs/performance.md measure, and the FMU's
# solver_step default, so each doStep is one RK4 step.
STEP = 0.1
# The columns of the time series sweep.py keeps, in this order after time.
RECORDED = ["depth", "pitch", "power", "cable_tension_top"]
# What is read after every step: the recorded outputs, then what only the statistics need.
READ = [*RECORDED, "hub_flow_speed_1", "hub_flow_speed_2"]
# fmi2Status values by name, for the status column (FMPy raises for anything above fmi2Warning).
STATUS_NAMES = {1: "fmi2Warning", 2: "fmi2Discard", 3: "fmi2Error", 4: "fmi2Fatal", 5: "fmi2Pending"}
# A case's message keeps this many distinct logged messages (a warning of every step would
# otherwise make a row of megabytes) and counts the rest.
KEPT_MESSAGES = 5

# What the FMU logged at fmi2Warning or worse since the case began, as (status, text); module-level
# like the callback itself, since FMPy's native logger proxy keeps one Python logger per process.
_LOGGED: list[tuple[int, str]] = []


def _capture(_env, _instance, status, category, message):
    if status >= fmi2Warning:
        text = message.decode("utf-8", "replace") if message is not None else ""
        _LOGGED.append((status, f"[{category.decode('utf-8', 'replace') if category else ''}] {text}"))


# Module-level so that ctypes never frees the function pointers while the FMU may still call them.
_LOGGER = fmi2CallbackLoggerTYPE(_capture)
_CALLOC = fmi2CallbackAllocateMemoryTYPE(calloc)
_FREE = fmi2CallbackFreeMemoryTYPE(free)


class FMU2SlaveNotingWarnings(FMU2Slave):
    """An FMU2Slave that notes the FMI functions that returned fmi2Warning: FMPy lets them pass
    silently (it raises only above fmi2Warning), and a warning the FMU did not log must still
    mark the case. (The name must start with FMU2: FMPy picks the functions to load by it.)"""

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.warned: list[str] = []

    def _call(self, fname, *args):
        result = super()._call(fname, *args)
        if self._functions[fname].restype == c_int and result == fmi2Warning:
            self.warned.append(fname)
        return result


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
            self.slave = FMU2SlaveNotingWarnings(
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
        self.slave.warned.clear()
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


def dask_setup(_worker):
    """Dask's preload hook, run as each worker of sweep.py's LocalCluster starts, a restarted one
    too: the worker ignores SIGINT, which a Ctrl-C sends the terminal's whole process group; the
    sweep's own process acts on it and stops the workers."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def quiet():
    """Silences this worker's Dask logs below ERROR: sweep.py's LocalCluster after a Ctrl-C, whose
    cancelled cases would each be logged as a warning."""
    logging.getLogger("distributed").setLevel(logging.ERROR)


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
    """Runs one case on an instantiated or reset slave; returns rows (time, *READ) at t = 0 and
    after each step.

    Communication points are i * STEP and each step the difference of two of them, as FMPy's
    simulate_fmu does, so a case matches simulate_fmu's run to round-off.
    """
    n = round(duration / STEP)
    refs = [variables[name].valueReference for name in READ]
    slave.setupExperiment(startTime=0.0)
    for name, value in start_values.items():
        _set(slave, variables[name], value)
    slave.enterInitializationMode()
    slave.exitInitializationMode()
    samples = np.empty((n + 1, len(READ) + 1))
    samples[0] = [0.0, *slave.getReal(refs)]
    for i in range(n):
        t, t_next = i * STEP, (i + 1) * STEP
        slave.doStep(currentCommunicationPoint=t, communicationStepSize=t_next - t)
        samples[i + 1] = [t_next, *slave.getReal(refs)]
    slave.terminate()
    return samples


def window_start(stats_from):
    """The index of the first sample of the statistics' window, which starts at stats_from."""
    return round(stats_from / STEP)


def summarize(samples, stats_from):
    """The per-case columns of results.* from the samples of every step (t = 0 included): the end
    values, and the statistics over the samples from t = stats_from to the end, both included
    (numpy's population standard deviation, ddof 0)."""
    _, depth, pitch, power, tension, hub_1, hub_2 = samples.T
    summary = {"final_depth": float(depth[-1]), "final_pitch_deg": float(np.degrees(pitch[-1]))}
    first = window_start(stats_from)
    quantities = {
        "depth": depth[first:],
        "pitch_deg": np.degrees(pitch[first:]),
        "power": power[first:],
        "tension": tension[first:],
    }
    for name, values in quantities.items():
        summary |= {
            f"mean_{name}": float(values.mean()),
            f"std_{name}": float(values.std()),
            f"min_{name}": float(values.min()),
            f"max_{name}": float(values.max()),
        }
    summary["mean_hub_flow_speed"] = float(((hub_1[first:] + hub_2[first:]) / 2).mean())
    return summary


def message(logged, warned=()):
    """The message column: the distinct logged texts in order, the first KEPT_MESSAGES of them,
    else the FMI functions that returned fmi2Warning without logging why."""
    texts = list(dict.fromkeys(text for _, text in logged))
    if not texts:
        return "; ".join(f"{name} returned fmi2Warning" for name in dict.fromkeys(warned))
    more = len(texts) - KEPT_MESSAGES
    return " | ".join(texts[:KEPT_MESSAGES]) + (f" | ... and {more} more distinct messages" if more > 0 else "")


def run_case(fmu_bytes, start_values, duration, output_interval, stats_from):
    """Runs one case; returns (summary columns, time series (time, *RECORDED) at output_interval
    or None).

    status is ok, warning (the FMU logged a warning, or a call returned fmi2Warning: the run went
    on and its results stand, but read the message), or the status of a failing FMI call, which
    ends the case; message is what the FMU logged at fmi2Warning or worse (else FMPy's exception
    text). The sweep records the case and goes on.
    """
    for name, value in (("duration", duration), ("stats_from", stats_from), ("output_interval", output_interval)):
        if not math.isclose(round(value / STEP) * STEP, value, abs_tol=1e-9):
            raise ValueError(f"{name} {value} s is not a multiple of the {STEP} s step")
    every = round(output_interval / STEP)
    fmu = _loaded(fmu_bytes)
    _LOGGED.clear()
    slave = None
    try:
        slave = fmu.instance()
        samples = simulate(slave, fmu.variables, start_values, duration)
    except FMICallException as failure:
        fmu.discard()
        text = message(_LOGGED) or str(failure)
        return {"status": STATUS_NAMES.get(failure.status, str(failure.status)), "message": text}, None
    warned = _LOGGED or slave.warned
    summary = summarize(samples, stats_from) | {
        "status": "warning" if warned else "ok",
        "message": message(_LOGGED, slave.warned),
    }
    return summary, samples[::every, : len(RECORDED) + 1]
