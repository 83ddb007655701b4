"""Getting, setting and (de)serializing the FMU state: a restored run repeats bit for bit, and a
damaged blob is refused."""

import pytest
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import fmi2Error

from conftest import advance, initialize

INPUTS = {"fill_fore": 0.6, "fill_aft": 0.45, "flow_speed": 1.8}


def test_serialized_state_replays_bit_identically(new_slave, vr, output_vrs):
    slave = new_slave("replay")
    initialize(slave, vr, INPUTS)
    advance(slave, 0.0, 100.0, 1.0)
    blob = slave.serializeFMUstate(slave.getFMUstate())
    first = advance(slave, 100.0, 200.0, 1.0, output_vrs)

    state = slave.deSerializeFMUstate(blob)
    slave.setFMUstate(state)
    second = advance(slave, 100.0, 200.0, 1.0, output_vrs)
    slave.freeFMUstate(state)
    assert second == first


def test_in_memory_state_replays_bit_identically(new_slave, vr, output_vrs):
    slave = new_slave("rewind")
    initialize(slave, vr, INPUTS)
    advance(slave, 0.0, 50.0, 1.0)
    state = slave.getFMUstate()
    first = advance(slave, 50.0, 80.0, 0.5, output_vrs)
    slave.setFMUstate(state)
    second = advance(slave, 50.0, 80.0, 0.5, output_vrs)
    slave.freeFMUstate(state)
    assert second == first


def _truncated(blob):
    return blob[:-1]


def _bad_magic(blob):
    return bytes([blob[0] ^ 0xFF]) + blob[1:]


def _trailing_byte(blob):
    return blob + b"\x00"


def _empty(blob):
    return b""


@pytest.mark.parametrize("damage", [_truncated, _bad_magic, _trailing_byte, _empty], ids=lambda f: f.__name__[1:])
def test_damaged_blob_refused(new_slave, vr, damage):
    slave = new_slave("damaged")
    initialize(slave, vr)
    advance(slave, 0.0, 10.0, 1.0)
    blob = slave.serializeFMUstate(slave.getFMUstate())
    assert len(blob) > 1
    with pytest.raises(FMICallException) as failure:
        slave.deSerializeFMUstate(damage(blob))
    assert failure.value.function == "fmi2DeSerializeFMUstate"
    assert failure.value.status == fmi2Error
