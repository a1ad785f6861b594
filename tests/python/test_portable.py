"""The packaged unit's binary is one that any x86_64 Linux host can load and
that an importer can load and unload thousands of times in one process:

- it needs only the C runtime (readelf -d: NEEDED is a subset of libc, libm,
  libgcc_s, ld-linux-x86-64, libpthread, libdl, librt): no font or plotting
  libraries;
- no symbol it takes from glibc is newer than GLIBC_2.28 (objdump -T), so it
  loads on RHEL 8, Debian 10, Ubuntu 18.04 and newer;
- a C harness (tests/c/load_cycles.c) runs 3000 dlopen / instantiate / set up /
  initialize / 5 doSteps / free / dlclose cycles: the library is really
  unmapped after dlclose, and the peak resident set grows less than 2 MiB
  after the first 200 cycles (a leak per load would grow it by the number of
  loads times what is leaked).
"""

import pathlib
import re
import shutil
import subprocess
import zipfile

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
HARNESS = ROOT / "tests" / "c" / "load_cycles.c"
ALLOWED_NEEDED = {"libc", "libm", "libgcc_s", "ld-linux-x86-64", "libpthread", "libdl", "librt"}
OLDEST_GLIBC = (2, 28)
CYCLES = 3000
WARMUP = 200
MAX_GROWTH_KIB = 2 * 1024


def tool(name):
    path = shutil.which(name)
    if path is None:
        pytest.fail(f"{name} is not installed (tools/setup.sh installs binutils and gcc)")
    return path


@pytest.fixture(scope="module")
def unit(fmu_path, tmp_path_factory):
    """The unit extracted into a temporary directory: (crane.so, GUID, resources URI)."""
    root = tmp_path_factory.mktemp("unit")
    with zipfile.ZipFile(fmu_path) as z:
        z.extractall(root)
    xml = (root / "modelDescription.xml").read_text()
    guid = re.search(r'guid="([^"]+)"', xml).group(1)
    return root / "binaries" / "linux64" / "crane.so", guid, (root / "resources").as_uri()


def test_needs_only_the_c_runtime(unit):
    so, _, _ = unit
    out = subprocess.run([tool("readelf"), "-d", str(so)], check=True, capture_output=True, text=True).stdout
    needed = re.findall(r"\(NEEDED\)\s+Shared library: \[([^\]]+)\]", out)
    assert needed, f"readelf found no NEEDED entries:\n{out}"
    stems = {n.split(".so")[0] for n in needed}
    assert stems <= ALLOWED_NEEDED, f"crane.so needs {sorted(stems - ALLOWED_NEEDED)} besides the C runtime"


def test_newest_glibc_symbol_is_at_most_2_28(unit):
    so, _, _ = unit
    out = subprocess.run([tool("objdump"), "-T", str(so)], check=True, capture_output=True, text=True).stdout
    versions = {tuple(int(x) for x in v.split(".")) for v in re.findall(r"GLIBC_(\d+(?:\.\d+)+)", out)}
    assert versions, f"objdump -T found no GLIBC_ symbol versions:\n{out[:2000]}"
    newest = max(versions)
    assert newest <= OLDEST_GLIBC, f"crane.so needs GLIBC_{'.'.join(map(str, newest))} (allowed: up to 2.28)"


@pytest.fixture(scope="module")
def harness(tmp_path_factory):
    exe = tmp_path_factory.mktemp("harness") / "load_cycles"
    subprocess.run([tool("gcc"), "-O2", "-Wall", "-o", str(exe), str(HARNESS), "-ldl"], check=True)
    return exe


def test_load_cycles_leak_nothing_and_unload_the_library(unit, harness):
    so, guid, resources = unit
    run = subprocess.run(
        [str(harness), str(so), guid, resources, str(CYCLES)],
        capture_output=True,
        text=True,
        timeout=1800,  # a hang, not a speed limit
    )
    assert run.returncode == 0, f"harness failed:\n{run.stdout}\n{run.stderr}"
    report = dict(line.split() for line in run.stdout.splitlines())
    assert report["mapped_after_dlclose"] == "0", "crane.so stays mapped after dlclose (something pins it)"
    assert report["mapped_after_dlclose_end"] == "0"
    growth = int(report["peak_rss_kib_end"]) - int(report["peak_rss_kib_after_200"])
    print(f"peak RSS growth over cycles {WARMUP}..{CYCLES}: {growth} KiB")
    assert growth < MAX_GROWTH_KIB, f"peak RSS grew {growth} KiB over {CYCLES - WARMUP} load cycles"
