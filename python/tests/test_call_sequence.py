"""Calls the FMI 2.0 state machine or the variable table forbids must fail with fmi2Error, be
logged for the calling instance, and leave the instance's values untouched."""

import math

import pytest
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import fmi2Error

from conftest import LOG, advance, expect_error, initialize

UNKNOWN_VR = 9999


def started(new_slave, vr, name):
    """An instance past initialization that has done one step."""
    slave = new_slave(name)
    initialize(slave, vr)
    advance(slave, 0.0, 1.0, 1.0)
    return slave


def test_do_step_before_initialization(new_slave, log_categories):
    slave = new_slave("early_step")
    expect_error(lambda: slave.doStep(0.0, 1.0), "early_step", log_categories)


def test_do_step_before_exit_initialization(new_slave, vr, log_categories):
    slave = new_slave("init_step")
    slave.setupExperiment(startTime=0.0)
    slave.enterInitializationMode()
    expect_error(lambda: slave.doStep(0.0, 1.0), "init_step", log_categories)


def test_fixed_parameter_after_initialization(new_slave, vr, log_categories):
    slave = started(new_slave, vr, "late_param")
    before = slave.getReal([vr["initial_depth"]])
    expect_error(lambda: slave.setReal([vr["initial_depth"]], [80.0]), "late_param", log_categories)
    assert slave.getReal([vr["initial_depth"]]) == before


def test_set_output(new_slave, vr, log_categories):
    slave = started(new_slave, vr, "set_output")
    expect_error(lambda: slave.setReal([vr["depth"]], [10.0]), "set_output", log_categories)


def test_set_unknown_value_reference(new_slave, vr, log_categories):
    slave = started(new_slave, vr, "set_unknown")
    expect_error(lambda: slave.setReal([UNKNOWN_VR], [1.0]), "set_unknown", log_categories)


def test_get_unknown_value_reference(new_slave, vr, log_categories):
    slave = started(new_slave, vr, "get_unknown")
    expect_error(lambda: slave.getReal([UNKNOWN_VR]), "get_unknown", log_categories)


def test_get_integer_of_real_variable(new_slave, vr, log_categories):
    slave = started(new_slave, vr, "wrong_type")
    expect_error(lambda: slave.getInteger([vr["depth"]]), "wrong_type", log_categories)


def test_set_boolean_of_real_variable(new_slave, vr, log_categories):
    slave = started(new_slave, vr, "wrong_type_set")
    expect_error(lambda: slave.setBoolean([vr["fill_fore"]], [True]), "wrong_type_set", log_categories)


@pytest.mark.parametrize(
    "name, good, bad",
    [
        ("flow_speed", 1.2, math.nan),
        ("fill_fore", 0.6, 1.5),
        ("fill_aft", 0.4, math.inf),
        ("flow_speed", 1.2, -1.0),
    ],
    ids=["flow_speed=nan", "fill_fore=1.5", "fill_aft=inf", "flow_speed=-1"],
)
def test_invalid_input_rejected_and_value_kept(new_slave, vr, log_categories, name, good, bad):
    slave = started(new_slave, vr, "bad_input")
    slave.setReal([vr[name]], [good])
    expect_error(lambda: slave.setReal([vr[name]], [bad]), "bad_input", log_categories)
    assert slave.getReal([vr[name]]) == [good]


def test_logger_receives_instance_name_for_every_error(new_slave, vr):
    """Two live instances: each error is reported under the name of the instance that made it."""
    a = started(new_slave, vr, "first")
    b = started(new_slave, vr, "second")
    before = len(LOG)
    for slave in (b, a):
        with pytest.raises(FMICallException):
            slave.getReal([UNKNOWN_VR])
    errors = [r.instance for r in LOG[before:] if r.status == fmi2Error]
    assert "first" in errors and "second" in errors, LOG[before:]


@pytest.mark.parametrize("step", [0.0, -1.0, math.nan, math.inf])
def test_bad_communication_step_refused(new_slave, vr, log_categories, step):
    slave = started(new_slave, vr, "bad_step")
    before = slave.getReal([vr["depth"], vr["x"]])
    expect_error(lambda: slave.doStep(1.0, step), "bad_step", log_categories)
    assert slave.getReal([vr["depth"], vr["x"]]) == before


def test_communication_point_must_match_the_instance_time(new_slave, vr, log_categories):
    slave = started(new_slave, vr, "wrong_time")
    expect_error(lambda: slave.doStep(5.0, 1.0), "wrong_time", log_categories)
    # The rejected call changed nothing: stepping on from t = 1 s still works.
    slave.doStep(1.0, 1.0)


def test_capabilities_declared_false_are_errors_with_a_reason(new_slave, vr, log_categories):
    # The input and output derivatives, declared since, are test_derivatives.py's.
    slave = started(new_slave, vr, "capabilities")
    before = len(LOG)
    expect_error(
        lambda: slave.getDirectionalDerivative([vr["depth"]], [vr["flow_speed"]], [1.0]), "capabilities", log_categories
    )
    assert any("providesDirectionalDerivative is false" in r.message for r in LOG[before:])


def test_unknown_log_category_refused(new_slave, log_categories):
    slave = new_slave("categories")
    expect_error(lambda: slave.setDebugLogging(True, ["noSuchCategory"]), "categories", log_categories)
    slave.setDebugLogging(True, ["logCalls"])
