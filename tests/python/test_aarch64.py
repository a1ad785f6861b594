"""The FMI 3.0 unit's aarch64 Linux binary, binaries/aarch64-linux/crane.so (cross-built by
tools/build-aarch64.sh), driven by the project's C importer (tests/c/importer.c) compiled with
aarch64-linux-gnu-gcc and run under qemu-user (qemu-aarch64 -L /usr/aarch64-linux-gnu):

- it is an aarch64 ELF that needs only the C runtime (libc, libm, libgcc_s, the loader) and no
  glibc symbol newer than GLIBC_2.28, like the x86_64 binary (test_portable.py);
- through fmi3* it reproduces every MODEL.md §7 row (Tables 2 and 3), fails a bad parameter
  with fmi3Error and a logged message, restores a saved or serialized state bit for bit, runs
  10^5 steps and opens the maneuver script of the unit's resources/;
- every value the importer reads agrees with the x86_64 binary's to 1e-9 of its quantity's
  scale (the same code; the libm differs only in rounding);
- crane.fmu (FMI 2.0, which names no aarch64 folder) carries no aarch64 binary.

These tests need the unit built with its aarch64 binary: CRANE_PLATFORMS=all (tools/test.sh)
or a list naming aarch64-linux. Without it they are skipped, and say so.
"""

import math
import os
import pathlib
import re
import shutil
import subprocess
import zipfile

import fmpy
import pytest
from conftest import FMU, FMU3
from spec_tables import AMPLITUDE_TOL, PSI_REL_TOL, T_TOL, TABLE2, TABLE3

ROOT = pathlib.Path(__file__).resolve().parents[2]
C_DIR = ROOT / "tests" / "c"
FMI_HEADERS = pathlib.Path(fmpy.__file__).parent / "c-code"
SYSROOT = "/usr/aarch64-linux-gnu"  # libc6-arm64-cross: the aarch64 C runtime qemu loads
AGREE_REL = 1e-9
TIMEOUT = 1800  # s: catches a hang; the emulated run takes well under a minute
D = 0.6  # m, Table 1's travel distance
FMI3_ERROR = 3
ALLOWED_NEEDED = {"libc", "libm", "libgcc_s", "ld-linux-aarch64", "libpthread", "libdl", "librt"}
OLDEST_GLIBC = (2, 28)

_PLATFORMS = os.environ.get("CRANE_PLATFORMS", "")
_NAMED = _PLATFORMS == "all" or "aarch64-linux" in _PLATFORMS.split(",")
pytestmark = pytest.mark.skipif(
    not _NAMED,
    reason=f"NOT TESTED: the aarch64 Linux binary was not built (CRANE_PLATFORMS={_PLATFORMS or 'unset: host only'}); "
           "build and test it with CRANE_PLATFORMS=all bash tools/setup.sh, as tools/test.sh does",
)


def tool(name):
    path = shutil.which(name)
    if path is None:
        pytest.fail(f"{name} is not installed (tools/build-aarch64.sh installs gcc-aarch64-linux-gnu and qemu-user)")
    return path


def run(cmd, **kw):
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=TIMEOUT, **kw)
    assert done.returncode == 0, f"{cmd[0]} exited with {done.returncode}:\n{done.stdout}\n{done.stderr}"
    return done


@pytest.fixture(scope="module")
def unit(tmp_path_factory):
    """The FMI 3.0 unit unpacked: (root, aarch64 crane.so, x86_64 crane.so)."""
    root = tmp_path_factory.mktemp("unit3")
    with zipfile.ZipFile(FMU3) as z:
        z.extractall(root)
    arm = root / "binaries" / "aarch64-linux" / "crane.so"
    assert arm.is_file(), (f"{FMU3.name} has no binaries/aarch64-linux/crane.so although CRANE_PLATFORMS="
                           f"{_PLATFORMS} names it: build it with CRANE_PLATFORMS=all bash tools/setup.sh")
    return root, arm, root / "binaries" / "x86_64-linux" / "crane.so"


def parse(path):
    values = {}
    for line in pathlib.Path(path).read_text().splitlines():
        key, value = line.rsplit(" ", 1)
        values[key] = float(value)
    return values


@pytest.fixture(scope="module")
def results(unit, tmp_path_factory):
    """The importer's values through fmi3*: {"aarch64": {key: value}, "x86_64": {...}}."""
    root, arm, x86 = unit
    work = tmp_path_factory.mktemp("importer_aarch64")
    flags = ["-std=c99", "-Wall", "-Wextra", "-pedantic", "-Werror", "-O2", f"-I{FMI_HEADERS}"]
    src = str(C_DIR / "importer.c")
    native, cross = work / "importer", work / "importer-aarch64"
    run([tool("gcc"), *flags, src, "-o", str(native), "-ldl", "-lm"])
    run([tool("aarch64-linux-gnu-gcc"), *flags, src, "-o", str(cross), "-ldl", "-lm"])
    md = root / "modelDescription.xml"
    resources = str(root / "resources") + os.sep
    run([str(native), str(x86), str(md), resources, str(work / "x86_64.txt")])
    run([tool("qemu-aarch64"), "-L", SYSROOT, str(cross), str(arm), str(md), resources, str(work / "aarch64.txt")])
    return {"aarch64": parse(work / "aarch64.txt"), "x86_64": parse(work / "x86_64.txt")}


def test_the_binary_is_aarch64_and_needs_only_the_c_runtime(unit):
    _, arm, _ = unit
    header = run([tool("aarch64-linux-gnu-readelf"), "-h", str(arm)]).stdout
    assert re.search(r"Machine:\s+AArch64", header), header
    dynamic = run([tool("aarch64-linux-gnu-readelf"), "-d", str(arm)]).stdout
    needed = re.findall(r"\(NEEDED\)\s+Shared library: \[([^\]]+)\]", dynamic)
    assert needed, f"readelf found no NEEDED entries:\n{dynamic}"
    stems = {n.split(".so")[0] for n in needed}
    assert stems <= ALLOWED_NEEDED, f"crane.so needs {sorted(stems - ALLOWED_NEEDED)} besides the C runtime"


def test_newest_glibc_symbol_is_at_most_2_28(unit):
    _, arm, _ = unit
    out = run([tool("aarch64-linux-gnu-readelf"), "-W", "--dyn-syms", "-V", str(arm)]).stdout
    versions = {tuple(int(x) for x in v.split(".")) for v in re.findall(r"GLIBC_(\d+(?:\.\d+)+)", out)}
    assert versions, f"readelf found no GLIBC_ symbol versions:\n{out[:2000]}"
    newest = max(versions)
    assert newest <= OLDEST_GLIBC, f"crane.so needs GLIBC_{'.'.join(map(str, newest))} (allowed: up to 2.28)"


def test_the_fmi2_unit_carries_no_aarch64_binary():
    names = zipfile.ZipFile(FMU).namelist()
    assert not [n for n in names if "aarch64" in n], "FMI 2.0 names no aarch64 platform folder"
    assert "binaries/linux64/crane.so" in names


ROWS = [("table2", f"dtau{row[1]:.2f}", row) for row in TABLE2] + \
       [("table3", f"h{row[0]:g}", row) for row in TABLE3]


@pytest.mark.parametrize("table,name,row", ROWS, ids=[f"{t}-{n}" for t, n, _ in ROWS])
def test_spec_row_on_aarch64(results, table, name, row):
    v = results["aarch64"]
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
    assert 0 < v[p + "omega_n[1]"] < v[p + "omega_n[2]"]


def test_fmi3_functions_on_aarch64(results):
    v = results["aarch64"]
    assert v["bad.exit_status"] == FMI3_ERROR and v["bad.log_names_h"] == 1, "fmi3Error with h = 0.6 named in the log"
    assert v["bad.step_status"] == FMI3_ERROR and v["bad.alive"] == 1
    assert v["state.set_mismatches"] == 0, "fmi3SetFMUState: the 600 steps after it repeat bit for bit"
    assert v["state.deserialized_mismatches"] == 0, "fmi3DeserializeFMUState: the same"
    assert v["long.steps"] == 1e5
    assert all(math.isfinite(x) for k, x in v.items() if k.startswith("long."))
    assert v["long.end.x"] == pytest.approx(D, abs=1e-9) and v["long.end.v"] == pytest.approx(0.0, abs=1e-9)
    # pick_place.rhai from resources/: out to 0.6 m and back to rest at 0
    assert v["maneuver.exit_status"] == 0
    assert v["maneuver.x_max"] == pytest.approx(0.6, abs=1e-9)
    assert v["maneuver.end.x"] == pytest.approx(0.0, abs=1e-9)
    assert v["done"] == 1


def test_aarch64_and_x86_64_agree_on_every_value(results):
    """Normwise relative agreement, each value against the scale of its quantity (the largest
    |value| of that output or parameter over every scenario and both binaries), as between
    Linux and Windows (test_windows.py): a quantity through zero differs at its scale's
    rounding level, not its own."""
    arm, x86 = results["aarch64"], results["x86_64"]
    assert arm.keys() == x86.keys()
    scale = {}
    for key in arm:
        q = key.rsplit(".", 1)[-1]
        scale[q] = max(scale.get(q, 0.0), abs(arm[key]), abs(x86[key]))
    disagree = []
    for key, a in arm.items():
        b = x86[key]
        rel = 0.0 if a == b else abs(a - b) / scale[key.rsplit(".", 1)[-1]]
        if rel > AGREE_REL:
            disagree.append(f"{key}: aarch64 {a!r}, x86_64 {b!r} ({rel:.3g} of its scale)")
    same = sum(arm[k] == x86[k] for k in arm)
    print(f"{len(arm)} values, {same} bit-identical between aarch64 and x86_64")
    assert disagree == [], "\n".join(disagree)
