"""The unit's two binaries, binaries/linux64/crane.so and binaries/win64/crane.dll, driven by
the project's C importer (tests/c/importer.c): compiled with gcc against the .so, and with
x86_64-w64-mingw32-gcc and run under wine64 against the DLL.

- the DLL imports only Windows system DLLs (no MinGW runtime to ship) and exports the same
  fmi2 functions as the .so;
- each binary reproduces every MODEL.md §7 row (Tables 2 and 3), fails a bad parameter with
  fmi2Error and a logged message without taking the process down, restores a saved or
  serialized state bit for bit, and runs 10^5 steps;
- every value the importer reads agrees between Linux and Windows to 1e-12 of its quantity's
  scale (253 of 295 values are bit-identical; the rest differ at rounding level);
- both units' binaries on both platforms (crane.fmu through fmi2Instantiate's resource URI,
  crane-fmi3.fmu through fmi3InstantiateCoSimulation's native resourcePath) open a maneuver
  script of the unit's resources/ named relative to them, from a folder whose name a URI
  must escape (a space and a %): file:///Z:/…/my%20units%20100%25/… and Z:\\…\\my units 100%\\…
  under wine.

Under wine the importer finds a test-only stand-in for bcryptprimitives.dll beside it
(tests/c/bcryptprimitives.c: wine 8 lacks ProcessPrng, which Rust's std imports on
Windows 10+); the unit never carries it. Wine runs in a prefix of its own per test session.

These tests need the unit built with its win64 binary (CRANE_PLATFORMS=all bash tools/setup.sh,
as tools/test.sh does, or a list naming win64). Without it they are skipped, and say so.
"""

import math
import os
import pathlib
import re
import shutil
import subprocess
import tempfile
import urllib.parse
import zipfile

import fmpy
import pytest
from conftest import FMU, FMU3
from spec_tables import AMPLITUDE_TOL, PSI_REL_TOL, T_TOL, TABLE2, TABLE3

ROOT = pathlib.Path(__file__).resolve().parents[2]
C_DIR = ROOT / "tests" / "c"
FMI_HEADERS = pathlib.Path(fmpy.__file__).parent / "c-code"
WINE = "/usr/lib/wine/wine64"
AGREE_REL = 1e-12
TIMEOUT = 900  # s: catches a hang; a run takes seconds
D = 0.6  # m, Table 1's travel distance
H = 0.5  # m, Table 1's container height (the bad parameter is h above it)
FMI2_ERROR = 3

# What a Windows 10 system provides; anything else (libgcc_s_seh-1.dll, libwinpthread-1.dll,
# libstdc++-6.dll, ...) would have to ship with the unit.
SYSTEM_DLLS = {"kernel32.dll", "ntdll.dll", "bcryptprimitives.dll", "advapi32.dll", "userenv.dll",
               "ws2_32.dll", "msvcrt.dll", "ucrtbase.dll", "bcrypt.dll", "user32.dll", "shell32.dll",
               "ole32.dll", "oleaut32.dll", "secur32.dll", "crypt32.dll", "dbghelp.dll"}

# tools/setup.sh builds the host's platform alone unless CRANE_PLATFORMS names more (all: every one)
_PLATFORMS = os.environ.get("CRANE_PLATFORMS", "")
pytestmark = pytest.mark.skipif(
    not (_PLATFORMS == "all" or "win64" in _PLATFORMS.split(",")),
    reason=f"NOT TESTED: the Windows binary was not built (CRANE_PLATFORMS={_PLATFORMS or 'unset: host only'}); "
           "build and test it with CRANE_PLATFORMS=all bash tools/setup.sh, as tools/test.sh does",
)


def run(cmd, **kw):
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=TIMEOUT, **kw)
    assert done.returncode == 0, f"{cmd[0]} exited with {done.returncode}:\n{done.stdout}\n{done.stderr}"
    return done


def win_path(p):
    """wine maps the Unix root to drive Z:."""
    return "Z:" + str(p).replace("/", "\\")


@pytest.fixture(scope="session")
def binaries(unzipped):
    so = pathlib.Path(unzipped) / "binaries" / "linux64" / "crane.so"
    dll = pathlib.Path(unzipped) / "binaries" / "win64" / "crane.dll"
    assert so.is_file(), "the unit has no binaries/linux64/crane.so"
    assert dll.is_file(), ("the unit has no binaries/win64/crane.dll: build it with `bash tools/setup.sh` "
                           "(or set CRANE_PLATFORMS=linux64 to test a unit without it)")
    return {"linux": so, "windows": dll}


@pytest.fixture(scope="session")
def work():
    d = pathlib.Path(tempfile.mkdtemp(prefix="crane_windows_"))
    yield d
    prefix = d / "wineprefix"
    if prefix.is_dir():  # ends the wineserver of this session's prefix only
        subprocess.run(["wineserver", "-k"], env={**os.environ, "WINEPREFIX": str(prefix)},
                       capture_output=True, timeout=60)
    shutil.rmtree(d, ignore_errors=True)


@pytest.fixture(scope="session")
def importers(work):
    """The importer compiled for Linux and for Windows: (native, exe)."""
    return compile_importers(work)


def wine_env(work):
    return {**os.environ, "WINEPREFIX": str(work / "wineprefix"), "WINEDEBUG": "-all",
            # the stand-in beside the importer, not wine's builtin; no Mono/Gecko install dialogs
            "WINEDLLOVERRIDES": "bcryptprimitives=n,b;mscoree=;mshtml=", "DISPLAY": ""}


def compile_importers(work):
    flags = ["-std=c99", "-Wall", "-Wextra", "-pedantic", "-Werror", "-O2", f"-I{FMI_HEADERS}"]
    src = str(C_DIR / "importer.c")
    native = work / "importer"
    run(["gcc", *flags, src, "-o", str(native), "-ldl", "-lm"])
    win = work / "win"
    win.mkdir()
    exe = win / "importer.exe"
    run(["x86_64-w64-mingw32-gcc", *flags, src, "-o", str(exe)])
    run(["x86_64-w64-mingw32-gcc", "-shared", "-O2", "-Wall", "-Wextra", "-Werror",
         "-o", str(win / "bcryptprimitives.dll"), str(C_DIR / "bcryptprimitives.c"),
         str(C_DIR / "bcryptprimitives.def"), "-ladvapi32"])
    return native, exe


def parse(path):
    values = {}
    for line in pathlib.Path(path).read_text().splitlines():
        key, value = line.rsplit(" ", 1)
        values[key] = float(value)
    return values


@pytest.fixture(scope="session")
def results(binaries, unzipped, work, importers):
    """The importer's values from both platforms: {"linux": {key: value}, "windows": {...}}."""
    native, exe = importers
    md = pathlib.Path(unzipped) / "modelDescription.xml"
    resources = pathlib.Path(unzipped) / "resources"
    run([str(native), str(binaries["linux"]), str(md), resources.as_uri(), str(work / "linux.txt")])
    run([WINE, str(exe), win_path(binaries["windows"]), win_path(md),
         "file:///" + win_path(resources).replace("\\", "/"), win_path(work / "windows.txt")],
        env=wine_env(work), cwd=str(exe.parent))
    return {"linux": parse(work / "linux.txt"), "windows": parse(work / "windows.txt")}


def objdump(dll):
    return run(["x86_64-w64-mingw32-objdump", "-p", str(dll)]).stdout


def test_dll_imports_only_windows_system_dlls(binaries):
    text = objdump(binaries["windows"])
    imports = [m.lower() for m in re.findall(r"DLL Name: (\S+)", text)]
    assert "kernel32.dll" in imports, f"no import table read from objdump -p:\n{text[:2000]}"
    foreign = [d for d in imports if d not in SYSTEM_DLLS and not d.startswith("api-ms-win-")]
    assert foreign == [], f"crane.dll needs DLLs a Windows system lacks: {foreign} (all: {imports})"
    print("crane.dll imports:", ", ".join(imports))


def test_dll_exports_the_same_fmi2_functions_as_the_so(binaries):
    text = objdump(binaries["windows"])
    start = text.index("[Ordinal/Name Pointer] Table")
    dll = set(re.findall(r"\]\s+(fmi2\w+)", text[start:]))
    nm = run(["nm", "-D", "--defined-only", str(binaries["linux"])]).stdout
    so = set(re.findall(r"\sT\s+(fmi2\w+)", nm))
    for name in ["fmi2Instantiate", "fmi2DoStep", "fmi2GetReal", "fmi2GetFMUstate", "fmi2GetDirectionalDerivative"]:
        assert name in so, f"the .so does not export {name}"
    assert dll == so, f"only in the .so: {so - dll}; only in the DLL: {dll - so}"


def test_linux_and_windows_agree_on_every_value(results):
    """Normwise relative agreement: each value against the scale of its quantity (the largest
    |value| of that output or parameter over every scenario and both platforms). The two
    binaries run the same code but not the same libm (glibc against MinGW's msvcrt), so a
    quantity that passes through zero (θ at the end of a move, v after it) differs at the
    rounding level of its scale, not of its own tiny value."""
    lin, win = results["linux"], results["windows"]
    assert lin.keys() == win.keys()
    assert lin["done"] == win["done"] == 1
    scale = {}
    for key in lin:
        q = key.rsplit(".", 1)[-1]
        scale[q] = max(scale.get(q, 0.0), abs(lin[key]), abs(win[key]))
    worst_key, worst, worst_own = None, 0.0, 0.0
    disagree = []
    for key, a in lin.items():
        b = win[key]
        s = scale[key.rsplit(".", 1)[-1]]
        rel = 0.0 if a == b else abs(a - b) / s
        worst_own = max(worst_own, 0.0 if a == b else abs(a - b) / max(abs(a), abs(b)))
        if rel > worst:
            worst_key, worst = key, rel
        if rel > AGREE_REL:
            disagree.append(f"{key}: linux {a!r}, windows {b!r} (relative to scale {s:.3g}: {rel:.3g})")
    same = sum(lin[k] == win[k] for k in lin)
    print(f"{len(lin)} values, {same} bit-identical; largest difference {worst:.3g} of its quantity's scale "
          f"({worst_key}), {worst_own:.3g} of its own value")
    assert disagree == [], "\n".join(disagree)


ROWS = [("table2", f"dtau{dtau:.2f}", row) for row in TABLE2 for dtau in [row[1]]] + \
       [("table3", f"h{row[0]:g}", row) for row in TABLE3]


@pytest.mark.parametrize("platform", ["linux", "windows"])
@pytest.mark.parametrize("table,name,row", ROWS, ids=[f"{t}-{n}" for t, n, _ in ROWS])
def test_spec_row(results, platform, table, name, row):
    v = results[platform]
    p = f"{table}.{name}."
    h, dtau, smallest, amps, psi, t_total = row
    assert v[p + "steps"] == 5, "m = 2n + 3 steps for n = 1"
    assert v[p + "dtau_used"] == pytest.approx(dtau, abs=1e-12)
    for k, want in enumerate(amps, start=1):
        assert v[p + f"A[{k}]"] == pytest.approx(want, abs=AMPLITUDE_TOL), f"A[{k}]"
    assert v[p + "t_a"] == pytest.approx(5 * dtau, abs=1e-12)
    assert v[p + "T"] == pytest.approx(t_total, abs=T_TOL)
    assert v[p + "psi"] == pytest.approx(psi, rel=PSI_REL_TOL)
    # rest-to-rest: at x = d, at rest, with the command over, once T has passed
    assert v[p + "x"] == pytest.approx(D, abs=1e-9)
    assert v[p + "v"] == pytest.approx(0.0, abs=1e-9)
    assert v[p + "u_acc"] == 0.0
    # the swing mode lies below the sloshing mode
    assert 0 < v[p + "omega_n[1]"] < v[p + "omega_n[2]"]


@pytest.mark.parametrize("platform", ["linux", "windows"])
def test_bad_parameter_is_an_error_with_a_message_and_the_process_goes_on(results, platform):
    v = results[platform]
    assert v["bad.exit_status"] == FMI2_ERROR, f"h = 0.6 > H = {H}: fmi2ExitInitializationMode fails"
    assert v["bad.log_count"] >= 1, "the logger callback received the reason"
    assert v["bad.log_names_h"] == 1, "the message names the parameter and its value (h = 0.6)"
    assert v["bad.step_status"] == FMI2_ERROR, "the failed instance refuses to step"
    assert v["bad.alive"] == 1 and v["done"] == 1, "the importer ran on after the failure"


@pytest.mark.parametrize("platform", ["linux", "windows"])
def test_restored_state_continues_bit_for_bit(results, platform):
    v = results[platform]
    assert v["state.set_mismatches"] == 0, "fmi2SetFMUstate: the 600 steps after it repeat bit for bit"
    assert v["state.deserialized_mismatches"] == 0, "fmi2DeSerializeFMUstate: the same"
    # the recorded window (0.8 s to 1.4 s) lies inside the move: the jib is under way
    assert 0 < v["state.end.x"] < D and v["state.end.v"] > 0


@pytest.mark.parametrize("platform", ["linux", "windows"])
def test_hundred_thousand_steps(results, platform):
    v = results[platform]
    assert v["long.steps"] == 1e5
    for key, value in v.items():
        if key.startswith("long."):
            assert math.isfinite(value), key
    # the move ended at t = T < 5 s: the jib rests at d with no command
    assert v["long.end.x"] == pytest.approx(D, abs=1e-9)
    assert v["long.end.v"] == pytest.approx(0.0, abs=1e-9)
    assert v["long.end.u_acc"] == 0.0
    # Ψ covers [0, t_a] only, so it no longer changes after t = 5 s
    assert v["long.end.psi"] == v["long.t5000.psi"]
    # the free response after the move is damped: its vibration amplitude (eq. 15) decays
    assert v["long.end.vib_amp"] < v["long.t5000.vib_amp"]


# ---- a maneuver from the unit's resources/, through both units' binaries on both platforms ----

# pick_place.rhai (resources/): move_to(0.6) + dwell(2) + set_level(0.05) + move_to(0) + dwell(1)
PICK_PLACE_FAR = 0.6  # m, its first leg's target
PICK_PLACE_STOP = 12.0  # s, the importer's run (importer.c: 12 000 steps of 1 ms)
SPACED = "my units 100%"  # a folder name a file URI must escape: %20 and %25


@pytest.fixture(scope="session")
def maneuver_runs(work, importers):
    """The importer's maneuver scenario (`maneuver = "pick_place.rhai"`, a relative name) per unit
    and platform: {("fmi2" | "fmi3", "linux" | "windows"): (values, stderr)}. Each unit is
    unpacked under a folder named SPACED, so its resources location carries escapes."""
    native, exe = importers
    runs = {}
    for unit, fmu, folders in [
        ("fmi2", FMU, {"linux": "linux64", "windows": "win64"}),
        ("fmi3", FMU3, {"linux": "x86_64-linux", "windows": "x86_64-windows"}),
    ]:
        unpacked = work / SPACED / unit
        with zipfile.ZipFile(fmu) as z:
            z.extractall(unpacked)
        md = unpacked / "modelDescription.xml"
        resources = unpacked / "resources"
        assert (resources / "pick_place.rhai").is_file(), f"{fmu.name} ships no resources/pick_place.rhai"
        for platform in ["linux", "windows"]:
            lib = unpacked / "binaries" / folders[platform] / ("crane.so" if platform == "linux" else "crane.dll")
            assert lib.is_file(), f"{fmu.name} has no {lib.relative_to(unpacked)}: build it with `bash tools/setup.sh`"
            out = work / f"maneuver-{unit}-{platform}.txt"
            if platform == "linux":
                # FMI 2.0: the URI (pathlib escapes the space and the %); FMI 3.0: the path and a /
                location = resources.as_uri() if unit == "fmi2" else str(resources) + "/"
                done = run([str(native), str(lib), str(md), location, str(out), "maneuver"])
            else:
                folder = win_path(resources)
                location = ("file:///" + urllib.parse.quote(folder.replace("\\", "/"), safe="/:")
                            if unit == "fmi2" else folder + "\\")
                done = run([WINE, str(exe), win_path(lib), win_path(md), location, win_path(out), "maneuver"],
                           env=wine_env(work), cwd=str(exe.parent))
            runs[unit, platform] = (parse(out), f"resource location {location!r}\n{done.stderr}")
    return runs


@pytest.mark.parametrize("platform", ["linux", "windows"])
@pytest.mark.parametrize("unit", ["fmi2", "fmi3"])
def test_a_maneuver_in_the_resources_opens_by_its_relative_name(maneuver_runs, unit, platform):
    v, log = maneuver_runs[unit, platform]
    assert v["maneuver.exit_status"] == 0, f"the unit could not open resources/pick_place.rhai: {log}"
    # the script's legs drove the jib: out to 0.6 m, back to 0, at rest before the run ends
    assert v["maneuver.x_max"] == pytest.approx(PICK_PLACE_FAR, abs=1e-9)
    assert v["maneuver.end.x"] == pytest.approx(0.0, abs=1e-9)
    assert v["maneuver.end.v"] == pytest.approx(0.0, abs=1e-9)
    assert v["maneuver.end.u_acc"] == 0.0
    assert 0 < v["maneuver.T"] < PICK_PLACE_STOP
