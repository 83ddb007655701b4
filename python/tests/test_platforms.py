"""The FMU's binaries for each platform, as they are packed (`cargo xtask fmu`).

- binaries/linux64 needs no glibc symbol newer than 2.28 (RHEL 8, Ubuntu 20.04 and later load
  it): `objdump -T` lists the versions of the symbols it imports.
- binaries/win64 exports the FMI 2.0 Co-Simulation API and FMI 3.0's (the FMI 3.0 FMU carries
  the same DLL as binaries/x86_64-windows) and imports only Windows' own DLLs (no
  mingw runtime DLL to ship beside it), and run under Wine by a small C importer
  (tests/win64/importer.c, cross-compiled with mingw-w64) it gives linux64's results: every
  output of the default experiment within 1e-7 of its unit's scale, and of a turbulent one
  within 1e-5 (the C runtimes' maths differ in the last bits). The same importer built for Linux
  runs binaries/linux64 and must give FMPy's results bit for bit, which checks the importer.

Wine 8 has no bcryptprimitives.dll, whose ProcessPrng Rust's standard library calls on Windows
10 and later; tests/win64/bcryptprimitives.c, built beside the importer (never into the FMU),
stands in for it. Wine's prefix is made once in target/wine (about 12 s; `wineboot --init`).
The tools come from Debian (`cargo xtask setup` installs them): binutils' objdump, mingw-w64
(`gcc-mingw-w64-x86-64`) and `wine64`; a missing one fails the test, it is not skipped.
"""

import math
import os
import pathlib
import re
import shutil
import subprocess
import zipfile

import pytest
from fmpy import simulate_fmu

from conftest import ROOT
from test_packaging import FMI2_CS_FUNCTIONS, FMI3_FUNCTIONS
from test_reference import unit_of

GLIBC_FLOOR = (2, 28)
SOURCES = ROOT / "tests" / "win64"
BUILD = ROOT / "target" / "win64-test"
WINEPREFIX = ROOT / "target" / "wine"
# Windows' own DLLs (and the API sets that stand for them) the win64 binary may import.
SYSTEM_DLLS = {"kernel32.dll", "ntdll.dll", "msvcrt.dll", "bcryptprimitives.dll", "ws2_32.dll", "userenv.dll"}
API_SET = re.compile(r"api-ms-win-[a-z0-9-]+\.dll")


def tool(*names: str) -> str:
    """The first of `names` found on PATH (or as a path), else the test fails saying what to install."""
    for name in names:
        found = shutil.which(name) or (name if os.path.isfile(name) else None)
        if found:
            return found
    pytest.fail(
        f"none of {', '.join(names)} was found; `cargo xtask setup` installs it as root "
        "(apt-get install binutils gcc-mingw-w64-x86-64 wine64)"
    )


def binary(fmu_path, name: str) -> bytes:
    with zipfile.ZipFile(fmu_path) as archive:
        names = archive.namelist()
        assert name in names, f"the FMU has no {name}; `cargo xtask fmu` packs every binary"
        return archive.read(name)


@pytest.fixture(scope="module")
def identifier(model_description):
    return model_description.coSimulation.modelIdentifier


@pytest.fixture(scope="module")
def linux64(fmu_path, identifier, tmp_path_factory):
    path = tmp_path_factory.mktemp("linux64") / f"{identifier}.so"
    path.write_bytes(binary(fmu_path, f"binaries/linux64/{identifier}.so"))
    return path


@pytest.fixture(scope="module")
def win64(fmu_path, identifier):
    """The DLL beside the importer and the ProcessPrng stand-in, in target/win64-test."""
    BUILD.mkdir(parents=True, exist_ok=True)
    path = BUILD / f"{identifier}.dll"
    path.write_bytes(binary(fmu_path, f"binaries/win64/{identifier}.dll"))
    return path


def glibc_versions(library: pathlib.Path) -> set[tuple[int, ...]]:
    """The GLIBC_x.y versions of the symbols `library` imports or defines, from `objdump -T`."""
    out = subprocess.run([tool("objdump"), "-T", str(library)], capture_output=True, text=True, check=True).stdout
    return {tuple(int(part) for part in v.split(".")) for v in re.findall(r"\bGLIBC_(\d+(?:\.\d+)+)\b", out)}


def test_linux64_needs_no_glibc_newer_than_2_28(linux64):
    versions = glibc_versions(linux64)
    # A library that names no glibc version at all would pass vacuously: it imports malloc & co.
    assert (2, 2, 5) in versions, f"objdump -T listed no GLIBC_2.2.5 symbol: {sorted(versions)}"
    newer = sorted(v for v in versions if v > GLIBC_FLOOR)
    assert newer == [], f"binaries/linux64 needs GLIBC {['.'.join(map(str, v)) for v in newer]}, above 2.28"


def test_the_floor_check_sees_a_newer_glibc():
    """The check itself, on a library this machine's toolchain links: the system's libm binds
    exp, log and pow to GLIBC_2.29 and hypot to GLIBC_2.35 (Debian 12 has glibc 2.36)."""
    libm = next((p for p in ["/lib/x86_64-linux-gnu/libm.so.6", "/lib64/libm.so.6"] if os.path.isfile(p)), None)
    assert libm, "no libm.so.6 found"
    assert max(glibc_versions(pathlib.Path(libm))) > GLIBC_FLOOR


def pe_tables(dll: pathlib.Path) -> tuple[list[str], list[str]]:
    """(exported names, imported DLLs) of a PE file, from mingw-w64's `objdump -p`."""
    out = subprocess.run(
        [tool("x86_64-w64-mingw32-objdump"), "-p", str(dll)], capture_output=True, text=True, check=True
    ).stdout
    exports_table = out.split("[Ordinal/Name Pointer] Table", 1)
    assert len(exports_table) == 2, "objdump -p shows no export table"
    exports = []
    for line in exports_table[1].splitlines()[1:]:
        match = re.match(r"\s*\[\s*\d+\]\s+(\S+)\s*$", line)
        if not match:
            break
        exports.append(match.group(1))
    imports = re.findall(r"DLL Name: (\S+)", out)
    return exports, imports


def test_win64_exports_the_fmi2_and_fmi3_apis_and_imports_only_windows_dlls(win64):
    exports, imports = pe_tables(win64)
    assert len(FMI2_CS_FUNCTIONS) + len(FMI3_FUNCTIONS) == 34 + 75
    assert sorted(exports) == sorted(FMI2_CS_FUNCTIONS + FMI3_FUNCTIONS)
    foreign = [name for name in imports if name.lower() not in SYSTEM_DLLS and not API_SET.fullmatch(name.lower())]
    assert imports and foreign == [], f"binaries/win64 imports DLLs that Windows does not have: {foreign}"


@pytest.fixture(scope="module")
def importers():
    """(importer.exe with bcryptprimitives.dll beside it, the Linux importer), built in
    target/win64-test."""
    BUILD.mkdir(parents=True, exist_ok=True)
    exe = BUILD / "importer.exe"
    mingw = tool("x86_64-w64-mingw32-gcc")
    flags = ["-O2", "-Wall", "-Wextra", "-Werror"]
    subprocess.run([mingw, *flags, "-o", str(exe), str(SOURCES / "importer.c")], check=True)
    subprocess.run(
        [mingw, *flags, "-shared", "-o", str(BUILD / "bcryptprimitives.dll"), str(SOURCES / "bcryptprimitives.c"), "-lbcrypt"],
        check=True,
    )
    native = BUILD / "importer"
    subprocess.run([tool("cc", "gcc"), *flags, "-o", str(native), str(SOURCES / "importer.c"), "-ldl"], check=True)
    return exe, native


@pytest.fixture(scope="module")
def wine():
    """Runs a command under Wine in target/wine's prefix; the prefix's wineserver is ended after
    the module's tests."""
    loader = tool("wine64", "wine", "/usr/lib/wine/wine64")
    env = dict(os.environ, WINEPREFIX=str(WINEPREFIX), WINEDEBUG="-all", WINEDLLOVERRIDES="mscoree,mshtml=")
    env.pop("DISPLAY", None)
    if not (WINEPREFIX / "system.reg").exists():
        WINEPREFIX.parent.mkdir(parents=True, exist_ok=True)
        subprocess.run([loader, "wineboot", "--init"], env=env, capture_output=True, timeout=600, check=True)

    def run(args, **kwargs):
        return subprocess.run([loader, *args], env=env, capture_output=True, text=True, timeout=600, **kwargs)

    yield run
    server = shutil.which("wineserver") or next(
        (p for p in ["/usr/lib/wine/wineserver64", "/usr/lib/wine/wineserver"] if os.path.isfile(p)), None
    )
    if server:
        subprocess.run([server, "-k"], env=env, capture_output=True, timeout=60)


def windows_path(path: pathlib.Path) -> str:
    """Wine's drive Z: is the Unix root."""
    return "Z:" + str(path).replace("/", "\\")


def importer_args(model_description, library: str, resources: str, stop, step, start_values, vrs):
    kind = {"Real": "r", "Integer": "i", "Enumeration": "i", "Boolean": "b", "String": "s"}
    by_name = {v.name: v for v in model_description.modelVariables}
    sets = []
    for name, value in start_values.items():
        v = by_name[name]
        text = str(int(value)) if v.type == "Boolean" else str(value)
        sets.append(f"{kind[v.type]}{v.valueReference}={text}")
    return [library, model_description.guid, resources, repr(stop), repr(step), *sets, "--", *map(str, vrs)]


def parse(stdout: str, vr_names: dict[int, str]) -> dict[str, float]:
    values = {}
    for line in stdout.splitlines():
        vr, value = line.split()
        values[vr_names[int(vr)]] = float(value)
    return values


def off_by_unit_scale(reference: dict[str, float], other: dict[str, float], units, tolerance) -> list[str]:
    """The outputs of `other` that differ from `reference` by more than `tolerance` of the largest
    magnitude among the reference's outputs of the same unit (as test_reference.py does)."""
    scale = {}
    for name, value in reference.items():
        scale[units[name]] = max(scale.get(units[name], 0.0), abs(value))
    return [
        f"{name}: {other[name]!r} against {value!r} ({abs(other[name] - value) / scale[units[name]]:.2e} of the scale)"
        for name, value in reference.items()
        if not abs(other[name] - value) <= tolerance * scale[units[name]]
    ]


CASES = {
    # The default experiment, laminar (1200 s).
    "laminar": ({}, 1e-7),
    # TI 10 %: the field's f32 FFTs, and through them every output, meet the C runtimes' maths.
    "turbulent": ({"turbulence_intensity": 0.1}, 1e-5),
}


@pytest.mark.parametrize("case", list(CASES))
def test_win64_under_wine_gives_linux64s_results(
    case, fmu_path, model_description, outputs, vr, linux64, win64, importers, wine, tmp_path
):
    start_values, tolerance = CASES[case]
    experiment = model_description.defaultExperiment
    stop, step = float(experiment.stopTime), float(experiment.stepSize)
    names = {vr[name]: name for name in outputs}
    vrs = [vr[name] for name in outputs]

    result = simulate_fmu(
        str(fmu_path), stop_time=stop, output_interval=step, start_values=start_values, output=outputs
    )
    assert math.isclose(result["time"][-1], stop)
    fmpy = {name: float(result[name][-1]) for name in outputs}

    exe, native = importers
    out = subprocess.run(
        [str(native), *importer_args(model_description, str(linux64), tmp_path.as_uri(), stop, step, start_values, vrs)],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert out.returncode == 0, out.stderr
    assert parse(out.stdout, names) == fmpy, "the Linux importer does not reproduce FMPy on binaries/linux64"

    resources = "file:///" + windows_path(tmp_path).replace("\\", "/")
    run = wine([str(exe), *importer_args(model_description, windows_path(win64), resources, stop, step, start_values, vrs)])
    assert run.returncode == 0, f"importer.exe under Wine failed ({run.returncode}): {run.stdout}{run.stderr}"
    windows = parse(run.stdout, names)
    assert sorted(windows) == sorted(fmpy)
    assert math.isclose(windows["depth"], fmpy["depth"], rel_tol=tolerance)
    off = off_by_unit_scale(fmpy, windows, unit_of(model_description), tolerance)
    assert off == [], f"{case}: win64 moved from linux64 by more than {tolerance:g} of a unit's scale:\n" + "\n".join(off)


def test_the_comparison_sees_a_moved_output(model_description):
    """The check itself: a millimetre in the depth or a microradian in the pitch fails it at
    1e-7 of the scale (557 m, the x position; 1 mrad), a picometre does not."""
    units = unit_of(model_description)
    reference = {"depth": 75.15, "x": 557.4, "pitch": 0.001, "power": 6.3e5}

    def off(**changes):
        moved = {name: reference[name] + change for name, change in changes.items()}
        return [line.split(":")[0] for line in off_by_unit_scale(reference, dict(reference, **moved), units, 1e-7)]

    assert off() == []
    assert off(depth=1e-3) == ["depth"]
    assert off(pitch=1e-6) == ["pitch"]
    assert off(depth=1e-12, power=1e-6) == []
