#!/usr/bin/env bash
# Builds crane.fmu and runs the default maneuver (Table 1 data) through it with FMPy. The
# units are packaged by `crane fmu` alone (CRANE_PACKAGER=package, tools/setup.sh): the first
# result waits for one build of the library, the unit's, not for the whole command line.
set -euo pipefail
cd "$(dirname "$0")/.."
CRANE_PACKAGER=package bash tools/setup.sh
.venv/bin/python tools/demo.py target/fmu/crane.fmu "$@"
