"""Build an SSP (System Structure and Parameterization 1.0) of the DualRotorOCT turbine wired to a
tip-speed-ratio controller FMU: target/ssp/TsrControl.ssp.

The .ssp is a zip of SystemStructure.ssd and resources/*.fmu. The controller FMU is built here
with pythonfmu from examples/ssp/tsr_controller_fmu.py and examples/tsr_law.py, so no binary FMU
is kept in the repository. The SSD binds generator_control = 2 (external) on the turbine and the
commanded ratio on the controller, and carries the OSP annotation of libcosim's fixed step.
examples/ssp/run_ssp.py runs it.

Run: .venv/bin/python examples/ssp/build_ssp.py [--ratio 8] [--fmu PATH] [--out PATH]
"""

import argparse
import pathlib
import sys
import tempfile
import xml.etree.ElementTree as ET
import zipfile

from pythonfmu import FmuBuilder

HERE = pathlib.Path(__file__).resolve().parent
EXAMPLES = HERE.parent
# The law and the master loop's names and step, shared with examples/tsr_controller.py; pythonfmu
# also needs the law importable when it imports the controller script to read its interface.
if str(EXAMPLES) not in sys.path:
    sys.path.insert(0, str(EXAMPLES))

from tsr_controller import EXTERNAL, FMU_PATH, RECORDED, ROOT, ROTORS, STEP  # noqa: E402
from tsr_law import PEAK_RATIO  # noqa: E402

SSP_PATH = ROOT / "target" / "ssp" / "TsrControl.ssp"
CONTROLLER_SCRIPT = HERE / "tsr_controller_fmu.py"
LAW = EXAMPLES / "tsr_law.py"

STOP_TIME = 120.0  # s: the DefaultExperiment, long enough for the law to settle the ratio

NAMESPACES = {
    "ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription",
    "ssc": "http://ssp-standard.org/SSP1/SystemStructureCommon",
    "ssv": "http://ssp-standard.org/SSP1/SystemStructureParameterValues",
    "osp": "http://opensimulationplatform.com/SSP/OSPAnnotations",
}
for _prefix, _uri in NAMESPACES.items():
    ET.register_namespace(_prefix, _uri)


def tag(qualified):
    prefix, name = qualified.split(":")
    return f"{{{NAMESPACES[prefix]}}}{name}"


def sub(parent, qualified, **attrib):
    return ET.SubElement(parent, tag(qualified), {k: str(v) for k, v in attrib.items()})


# (name, kind) of each component's connectors. The turbine has all that the master loop records,
# the controller's inputs among them: FMPy's SSP runner returns the connectors' values only.
TURBINE_CONNECTORS = [(f"generator_torque_{i}", "input") for i in ROTORS] + [(name, "output") for name in RECORDED]
CONTROLLER_CONNECTORS = [(f"{name}_{i}", "input") for name in ("rotor_speed", "hub_flow_speed") for i in ROTORS] + [
    (f"generator_torque_{i}", "output") for i in ROTORS
]
# (start element, start connector, end element, end connector): the names match on both sides.
CONNECTIONS = [
    ("turbine", name, "controller", name) for name, kind in CONTROLLER_CONNECTORS if kind == "input"
] + [("controller", name, "turbine", name) for name, kind in CONTROLLER_CONNECTORS if kind == "output"]


def component(elements, name, source, connectors, parameters):
    """A Component with its connectors and one inline parameter set of (name, type, value)."""
    element = sub(elements, "ssd:Component", name=name, source=source, type="application/x-fmu-sharedlibrary")
    block = sub(element, "ssd:Connectors")
    for connector, kind in connectors:
        sub(sub(block, "ssd:Connector", name=connector, kind=kind), "ssc:Real")
    values = sub(sub(sub(element, "ssd:ParameterBindings"), "ssd:ParameterBinding"), "ssd:ParameterValues")
    parameter_set = sub(values, "ssv:ParameterSet", version="1.0", name=f"{name}_parameters")
    block = sub(parameter_set, "ssv:Parameters")
    for parameter, kind, value in parameters:
        sub(sub(block, "ssv:Parameter", name=parameter), f"ssv:{kind}", value=value)


def system_structure(ratio, turbine_source, controller_source):
    """The SSD's XML text."""
    root = ET.Element(tag("ssd:SystemStructureDescription"), {"name": "TsrControl", "version": "1.0"})
    system = sub(root, "ssd:System", name="turbine_with_controller")
    elements = sub(system, "ssd:Elements")
    component(elements, "turbine", turbine_source, TURBINE_CONNECTORS, [("generator_control", "Integer", EXTERNAL)])
    component(elements, "controller", controller_source, CONTROLLER_CONNECTORS, [("tip_speed_ratio", "Real", ratio)])
    connections = sub(system, "ssd:Connections")
    for start_element, start_connector, end_element, end_connector in CONNECTIONS:
        sub(
            connections,
            "ssd:Connection",
            startElement=start_element,
            startConnector=start_connector,
            endElement=end_element,
            endConnector=end_connector,
        )
    experiment = sub(root, "ssd:DefaultExperiment", startTime=0.0, stopTime=STOP_TIME)
    annotation = sub(sub(experiment, "ssd:Annotations"), "ssc:Annotation", type="com.opensimulationplatform")
    sub(sub(annotation, "osp:Algorithm"), "osp:FixedStepAlgorithm", baseStepSize=STEP)
    ET.indent(root)
    return ET.tostring(root, encoding="unicode", xml_declaration=True) + "\n"


def build(ratio, turbine_fmu=FMU_PATH, out=SSP_PATH):
    """Writes the .ssp for a commanded ratio; returns its path."""
    turbine_source = f"resources/{pathlib.Path(turbine_fmu).name}"
    out = pathlib.Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix="tsr_controller_") as temp:
        controller = FmuBuilder.build_FMU(CONTROLLER_SCRIPT, dest=temp, project_files=[LAW])
        controller_source = f"resources/{controller.name}"
        with zipfile.ZipFile(out, "w", zipfile.ZIP_DEFLATED) as ssp:
            ssp.writestr("SystemStructure.ssd", system_structure(ratio, turbine_source, controller_source))
            ssp.write(turbine_fmu, turbine_source)
            ssp.write(controller, controller_source)
    return out


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--ratio", type=float, default=PEAK_RATIO, help="commanded tip-speed ratio")
    parser.add_argument("--fmu", type=pathlib.Path, default=FMU_PATH)
    parser.add_argument("--out", type=pathlib.Path, default=SSP_PATH)
    args = parser.parse_args()
    if not args.fmu.is_file():
        raise SystemExit(f"{args.fmu} is missing: run `cargo xtask fmu` first")
    print(f"wrote {build(args.ratio, args.fmu, args.out)}")


if __name__ == "__main__":
    main()
