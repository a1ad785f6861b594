"""Throughput of crane-sweep (1 and 2 LocalCluster workers) against the Rust study
(rayon on all cores) on the same cases: the MSIC at four step lengths and TORB on
25 depths h = (0.7 … 1.3) · 0.025 m, as tests/python/test_sweep.py runs them.

    .venv/bin/python python/crane_sweep/examples/throughput.py target/fmu/crane.fmu target/release/crane

Prints cases per second for each; the sweep's time counts from the first task
submitted to the last batch written (the cluster's start is not in it).
"""

import subprocess
import sys
import tempfile
from pathlib import Path

from crane_sweep import parse_grid, run_sweep

H_M = 0.025
RATIOS = [0.7 + 0.6 * k / 24 for k in range(25)]
DTAUS = [0.24, 0.27, 0.3, 0.36]


def main():
    fmu, crane = sys.argv[1], sys.argv[2]
    tmp = Path(tempfile.mkdtemp(prefix="crane-throughput-"))
    start = {
        "h": [r * H_M for r in RATIOS],
        "h_design": [H_M],
        "n_design": [1],
        "n_modes": [1],
        "dtau": DTAUS,
        "command": ["msic", "torb"],
    }
    for step, what in [(100.0, "one communication step to T (the study's integration)"),
                       (1e-3, "1 ms communication steps, max |delta| sampled at each")]:
        outputs = ["vib_amp", "psi"] + (["max_abs(delta)"] if step < 1 else [])
        grid = parse_grid({"start": start, "run": {"stop_time": "T", "step": step, "outputs": outputs}}, fmu)
        for workers in (1, 2):
            out = tmp / f"r-{step}-{workers}.parquet"
            s = run_sweep(grid, fmu, out, n_workers=workers, batch_size=10, progress=False)
            print(f"crane-sweep, {what}, {workers} worker(s): {s.ran} cases in {s.seconds:.2f} s = "
                  f"{s.cases_per_second:.1f} cases/s")
    cases = ", ".join(f'#{{ label: "{d!r}", command: msic(#{{ n_design: 1, dtau: {d!r} }}) }}' for d in DTAUS)
    script = tmp / "study.rhai"
    script.write_text(
        f"let c = crane(#{{ h: {H_M!r}, n: 1 }});\nlet ratios = [{', '.join(repr(r) for r in RATIOS)}];\n"
        "let t0 = timestamp();\nlet n = 0;\nfor k in 0..10 {\n"
        f'  let curves = sensitivity(c, [{cases}, #{{ label: "torb", command: torb() }}], '
        "#{ vary: \"h\", ratios: ratios });\n  n += (curves.len() + 1) * ratios.len();\n}\n"
        "print(`${n} ${t0.elapsed}`);\n"
    )
    out = subprocess.run([crane, "run", str(script), "--out", str(tmp / "study")], capture_output=True,
                         text=True, timeout=600, check=True)
    n, seconds = out.stdout.split()
    print(f"rayon study (crane run, 10 repetitions): {n} runs in {float(seconds):.3f} s = "
          f"{int(n) / float(seconds):.0f} runs/s")


if __name__ == "__main__":
    main()
