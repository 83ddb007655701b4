"""A second, independent importer: the Open Simulation Platform's libcosim (via libcosimpy) runs
the packaged FMU as a co-simulation slave and gets the same numbers as FMPy."""

from fmpy import simulate_fmu
from libcosimpy.CosimExecution import CosimExecution
from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
from libcosimpy.CosimObserver import CosimObserver
from libcosimpy.CosimSlave import CosimLocalSlave

STEP = 0.1
STOP = 120.0
OUTPUTS = ["depth", "x", "pitch", "cable_tension_top"]


def test_libcosim_runs_the_fmu_and_agrees_with_fmpy(fmu_path):
    log_output_level(CosimLogLevel.WARNING)
    execution = CosimExecution.from_step_size(step_size=int(STEP * 1e9))
    index = execution.add_local_slave(local_slave=CosimLocalSlave(fmu_path=str(fmu_path), instance_name="osp"))
    observer = CosimObserver.create_last_value()
    execution.add_observer(observer=observer)
    references = {v.name.decode(): v.reference for v in execution.slave_variables(index)}
    assert execution.simulate_until(target_time=int(STOP * 1e9))
    osp = observer.last_real_values(slave_index=index, variable_references=[references[n] for n in OUTPUTS])

    result = simulate_fmu(str(fmu_path), stop_time=STOP, step_size=STEP, output=OUTPUTS)
    for name, value in zip(OUTPUTS, osp):
        expected = float(result[name][-1])
        assert abs(value - expected) <= 1e-9 * max(1.0, abs(expected)), (name, value, expected)


def test_libcosim_reports_no_warning(fmu_path, capfd):
    # libcosim (and the FMI Library under it) log to the process's stderr: at INFO, a clean
    # import and run prints its one loading line and neither a warning nor an error.
    log_output_level(CosimLogLevel.INFO)
    try:
        execution = CosimExecution.from_step_size(step_size=int(STEP * 1e9))
        execution.add_local_slave(local_slave=CosimLocalSlave(fmu_path=str(fmu_path), instance_name="quiet"))
        assert execution.simulate_until(target_time=int(10.0 * 1e9))
    finally:
        log_output_level(CosimLogLevel.WARNING)
    out, err = capfd.readouterr()
    lines = (out + err).splitlines()
    assert any("[info]" in line and "Loading" in line for line in lines), lines
    flagged = [line for line in lines if "[warning]" in line or "[error]" in line or "[fatal]" in line]
    assert not flagged, flagged
