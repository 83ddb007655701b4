"""The FMU archive itself: a valid model description and a binary with the whole FMI 2 API."""

import ctypes
import pathlib
import re
import zipfile

from fmpy.validation import validate_fmu

from conftest import ROOT

# The FMI 2.0 functions a Co-Simulation FMU exports: 25 common ones and 9 for Co-Simulation.
FMI2_CS_FUNCTIONS = """
fmi2GetTypesPlatform fmi2GetVersion fmi2SetDebugLogging fmi2Instantiate fmi2FreeInstance
fmi2SetupExperiment fmi2EnterInitializationMode fmi2ExitInitializationMode fmi2Terminate fmi2Reset
fmi2GetReal fmi2GetInteger fmi2GetBoolean fmi2GetString fmi2SetReal fmi2SetInteger fmi2SetBoolean
fmi2SetString fmi2GetFMUstate fmi2SetFMUstate fmi2FreeFMUstate fmi2SerializedFMUstateSize
fmi2SerializeFMUstate fmi2DeSerializeFMUstate fmi2GetDirectionalDerivative
fmi2SetRealInputDerivatives fmi2GetRealOutputDerivatives fmi2DoStep fmi2CancelStep fmi2GetStatus
fmi2GetRealStatus fmi2GetIntegerStatus fmi2GetBooleanStatus fmi2GetStringStatus
""".split()

# Every function of FMI 3.0's fmi3Functions.h: the same binary serves the FMI 3.0 FMU
# (target/fmu/fmi3/, python/tests/test_fmi3.py), so it exports all of them.
FMI3_FUNCTIONS = """
fmi3GetVersion fmi3SetDebugLogging fmi3InstantiateModelExchange fmi3InstantiateCoSimulation
fmi3InstantiateScheduledExecution fmi3FreeInstance fmi3EnterInitializationMode
fmi3ExitInitializationMode fmi3EnterEventMode fmi3Terminate fmi3Reset
fmi3GetFloat32 fmi3GetFloat64 fmi3GetInt8 fmi3GetUInt8 fmi3GetInt16 fmi3GetUInt16 fmi3GetInt32
fmi3GetUInt32 fmi3GetInt64 fmi3GetUInt64 fmi3GetBoolean fmi3GetString fmi3GetBinary fmi3GetClock
fmi3SetFloat32 fmi3SetFloat64 fmi3SetInt8 fmi3SetUInt8 fmi3SetInt16 fmi3SetUInt16 fmi3SetInt32
fmi3SetUInt32 fmi3SetInt64 fmi3SetUInt64 fmi3SetBoolean fmi3SetString fmi3SetBinary fmi3SetClock
fmi3GetNumberOfVariableDependencies fmi3GetVariableDependencies fmi3GetFMUState fmi3SetFMUState
fmi3FreeFMUState fmi3SerializedFMUStateSize fmi3SerializeFMUState fmi3DeserializeFMUState
fmi3GetDirectionalDerivative fmi3GetAdjointDerivative fmi3EnterConfigurationMode
fmi3ExitConfigurationMode fmi3GetIntervalDecimal fmi3GetIntervalFraction fmi3GetShiftDecimal
fmi3GetShiftFraction fmi3SetIntervalDecimal fmi3SetIntervalFraction fmi3SetShiftDecimal
fmi3SetShiftFraction fmi3EvaluateDiscreteStates fmi3UpdateDiscreteStates
fmi3EnterContinuousTimeMode fmi3CompletedIntegratorStep fmi3SetTime fmi3SetContinuousStates
fmi3GetContinuousStateDerivatives fmi3GetEventIndicators fmi3GetContinuousStates
fmi3GetNominalsOfContinuousStates fmi3GetNumberOfEventIndicators fmi3GetNumberOfContinuousStates
fmi3EnterStepMode fmi3GetOutputDerivatives fmi3DoStep fmi3ActivateModelPartition
""".split()


def test_validate_fmu_finds_no_problems(fmu_path):
    assert validate_fmu(str(fmu_path)) == []


def test_archive_layout(fmu_path, model_description):
    identifier = model_description.coSimulation.modelIdentifier
    with zipfile.ZipFile(fmu_path) as archive:
        names = set(archive.namelist())
    binaries = {f"binaries/linux64/{identifier}.so", f"binaries/win64/{identifier}.dll"}
    assert {"modelDescription.xml", "documentation/index.html"} | binaries <= names
    assert {n for n in names if n.startswith("binaries/")} == binaries, "a binary that no test covers"


def test_binary_exports_all_fmi2_cs_functions(unzipdir, model_description):
    assert len(FMI2_CS_FUNCTIONS) == 34
    identifier = model_description.coSimulation.modelIdentifier
    library = ctypes.CDLL(str(pathlib.Path(unzipdir, "binaries", "linux64", identifier + ".so")))
    missing = [name for name in FMI2_CS_FUNCTIONS if not hasattr(library, name)]
    assert missing == []


def test_binary_exports_all_fmi3_functions(unzipdir, model_description):
    assert len(FMI3_FUNCTIONS) == len(set(FMI3_FUNCTIONS)) == 75
    identifier = model_description.coSimulation.modelIdentifier
    library = ctypes.CDLL(str(pathlib.Path(unzipdir, "binaries", "linux64", identifier + ".so")))
    assert [name for name in FMI3_FUNCTIONS if not hasattr(library, name)] == []


def test_version_and_platform(new_slave):
    slave = new_slave(instantiate=False)
    assert slave.fmi2GetVersion() == b"2.0"
    assert slave.fmi2GetTypesPlatform() == b"default"


def test_docs_document_every_variable(model_description):
    """docs/variables.md's table is a hand-kept reader's copy of variables.toml; the elements of
    an array such as `cable_x_0` .. `cable_x_10` are documented once as `cable_x_<i>`."""
    table = (ROOT / "docs" / "variables.md").read_text()
    documented = set(re.findall(r"^\| `([^`]+)` \|", table, flags=re.MULTILINE))
    names = {v.name for v in model_description.modelVariables}
    names = {name if name in documented else re.sub(r"_\d+$", "_<i>", name) for name in names}
    assert sorted(names - documented) == [], "add these to the variables table of docs/variables.md"
    assert sorted(documented - names - {re.sub(r"_\d+$", "_<i>", n) for n in names}) == [], "variables that are gone"


def test_type_names_are_unique_and_each_variable_gets_its_own_unit(fmu_path):
    """FMI 2.0 §2.2.3: SimpleType names are unique. Read straight from the XML, since FMPy's
    reader keeps one type per name and would resolve a variable to the wrong one."""
    import xml.etree.ElementTree as ET

    with zipfile.ZipFile(fmu_path) as archive:
        root = ET.fromstring(archive.read("modelDescription.xml"))
    types = root.findall("TypeDefinitions/SimpleType")
    names = [t.get("name") for t in types]
    assert len(names) == len(set(names)), f"SimpleType names used twice: {sorted({n for n in names if names.count(n) > 1})}"
    unit_of_type = {t.get("name"): t.find("Real").get("unit") for t in types}
    for v in root.findall("ModelVariables/ScalarVariable"):
        real = v.find("Real")
        if real is not None and real.get("declaredType") is not None:
            assert unit_of_type[real.get("declaredType")] == real.get("unit"), v.get("name")
