"""crane-sweep: grids of cases run on Dask workers through FMPy, results in Parquet.

The references are independent of the sweep: the Rust sensitivity study (the
`crane` binary running a rhai script), a plain serial FMPy loop that instantiates a
fresh unit per case, and MODEL.md §4/§6 (the MSIC leaves well under 1 % of TORB's
residual on its design plant).
"""

import csv
import fcntl
import json
import math
import os
import pathlib
import pty
import select
import signal
import struct
import subprocess
import sys
import termios
import time

import pyarrow.parquet as pq
import pytest
from conftest import ROOT, Unit

from crane_sweep import GridError, parse_grid, read_results, run_sweep
from crane_sweep.plot import PlotError, map_plot, residual_figure, residual_plot

CRANE = ROOT / "target" / "release" / "crane"
BIN = pathlib.Path(sys.executable).parent
H_M = 0.025  # the modelled depth of Table 1 (h/W = 0.1)
RATIOS = [0.7 + 0.6 * k / 24 for k in range(25)]  # as scripts/sensitivity.rhai spells them
DTAUS = [0.24, 0.27, 0.3, 0.36]  # the smallest feasible step (MODEL.md §7 Table 2) and longer ones
H_CONTAINER = 0.5  # SPEC Table 1: the container height H; a fill level h must stay below it
V_F, A_MAX = 0.3, 0.9  # SPEC Table 1: the cruise velocity and the largest acceleration


def torb_kinematics(d, t):
    """TORB's duration and its jib position at t (SPEC: trapezoidal when d > v_f²/a_max):
    accelerate at a_max for t_a = v_f/a_max, cruise, decelerate; T = t_a + d/v_f."""
    assert d > V_F**2 / A_MAX
    t_a = V_F / A_MAX
    duration = t_a + d / V_F
    assert t_a <= t <= duration - t_a, "t must fall in the cruise"
    return duration, V_F * (t - t_a / 2)


def toml_value(v):
    if isinstance(v, str):
        return f'"{v}"'
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, list):
        return "[" + ", ".join(toml_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{ " + ", ".join(f"{k} = {toml_value(x)}" for k, x in v.items()) + " }"
    return repr(v)


def write_grid(path, start, run):
    lines = ["[start]"] + [f"{k} = {toml_value(v)}" for k, v in start.items()]
    lines += ["[run]"] + [f"{k} = {toml_value(v)}" for k, v in run.items()]
    path.write_text("\n".join(lines) + "\n")
    return path


def serial(unzipped, model_description, cases, stop_time, step, outputs):
    """The plain loop: a fresh instance per case, stepped at k·step to the stop time."""
    md = model_description
    enum = {
        v.name: {it.name: int(it.value) for it in v.declaredType.items}
        for v in md.modelVariables
        if v.type == "Enumeration"
    }
    results = []
    for values in cases:
        u = Unit(unzipped, md, "serial")
        try:
            u.initialize(**{k: enum[k][v] if k in enum else v for k, v in values.items()})
            stop = u.get("T") if stop_time == "T" else stop_time
            peaks = {}
            names = [o[len("max_abs(") : -1] for o in outputs if o.startswith("max_abs(")]

            def sample():
                for n in names:
                    peaks[n] = max(peaks.get(n, 0.0), abs(u.get(n)))

            sample()
            n_steps = max(1, math.ceil(stop / step - 1e-9))
            t = 0.0
            for k in range(1, n_steps + 1):
                tn = stop if k == n_steps else min(k * step, stop)
                u.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=tn - t)
                t = tn
                sample()
            row = {}
            for o in outputs:
                if o.startswith("max_abs("):
                    row[f"max_abs_{o[8:-1]}"] = peaks[o[8:-1]]
                else:
                    row[o] = u.get(o)
            results.append(row)
        finally:
            u.free()
    return results


def rust_sensitivity(tmp_path):
    """Residuals of the Rust study (src/study/sensitivity.rs through the rhai binding):
    MSIC at each dtau designed for h_m, and TORB, on the plants h = ratio · h_m."""
    if not CRANE.is_file():
        pytest.fail(f"{CRANE} is not built: `cargo build --release --locked`")
    cases = ", ".join(f'#{{ label: "{d!r}", command: msic(#{{ n_design: 1, dtau: {d!r} }}) }}' for d in DTAUS)
    script = tmp_path / "study.rhai"
    script.write_text(
        f"let c = crane(#{{ h: {H_M!r}, n: 1 }});\n"
        f"let ratios = [{', '.join(repr(r) for r in RATIOS)}];\n"
        f'let curves = sensitivity(c, [{cases}, #{{ label: "torb", command: torb() }}], '
        '#{ vary: "h", ratios: ratios });\n'
        "for cv in curves { for i in 0..ratios.len() { print(`${cv.label} ${i} ${cv.residual[i]}`); } }\n"
    )
    out = subprocess.run(
        [str(CRANE), "run", str(script), "--out", str(tmp_path / "study_out")],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert out.returncode == 0, out.stderr
    residual = {}
    for line in out.stdout.splitlines():
        label, i, value = line.split()
        residual[(label, RATIOS[int(i)])] = float(value)
    assert len(residual) == 25 * 5
    return residual


def grid_200():
    start = {
        "h": [r * H_M for r in RATIOS],
        "h_design": [H_M],
        "n_design": [1],
        "n_modes": [1],
        "dtau": DTAUS,
        "command": ["msic", "torb"],
    }
    # One communication step to the end of the command: the unit's integrator then
    # stops only at the command's switch times, as the study's does (every extra
    # communication point is a landing point that moves the trajectory by ~rtol).
    run = {"stop_time": "T", "step": 100.0, "outputs": ["vib_amp", "psi", "T"]}
    return start, run


@pytest.fixture(scope="module")
def sweep_200(tmp_path_factory, fmu_path):
    tmp = tmp_path_factory.mktemp("sweep200")
    start, run = grid_200()
    grid = parse_grid({"start": start, "run": run}, fmu_path)
    assert grid.n_cases == 200
    summary = run_sweep(grid, fmu_path, tmp / "results.parquet", n_workers=2, batch_size=10, progress=False)
    return grid, summary, read_results(tmp / "results.parquet"), tmp


def test_200_cases_on_two_workers_equal_the_rust_sensitivity_study(sweep_200, tmp_path):
    grid, summary, table, _ = sweep_200
    assert (summary.ran, summary.failed, summary.workers) == (200, 0, 2)
    rust = rust_sensitivity(tmp_path)
    rows = table.to_pylist()
    assert len(rows) == 200
    for r in rows:
        ratio = RATIOS[[k for k, x in enumerate(RATIOS) if x * H_M == r["h"]][0]]
        label = "torb" if r["command"] == "torb" else repr(r["dtau"])
        expected = rust[(label, ratio)]
        assert r["error"] == ""
        assert abs(r["vib_amp"] - expected) <= 1e-9 * abs(expected), (r, expected)
    # MODEL.md §4: the MSIC (negated deceleration) cancels on its design plant, leaving
    # about 0.1 % of TORB's residual on the nonlinear model
    at_design = {r["dtau"]: r["vib_amp"] for r in rows if r["h"] == H_M and r["command"] == "msic"}
    torb = [r["vib_amp"] for r in rows if r["h"] == H_M and r["command"] == "torb"][0]
    assert all(v < 0.01 * torb for v in at_design.values()), (at_design, torb)


def test_200_cases_on_two_workers_equal_a_serial_fmpy_loop_exactly(sweep_200, unzipped, model_description):
    grid, _, table, _ = sweep_200
    rows = table.to_pylist()
    cases = [{k: r[k] for k in grid.names} for r in rows]
    expected = serial(unzipped, model_description, cases, "T", 100.0, ["vib_amp", "psi", "T"])
    for r, e in zip(rows, expected):
        assert (r["vib_amp"], r["psi"], r["T"]) == (e["vib_amp"], e["psi"], e["T"]), (r, e)
    # the grid's index and key: every case once, in grid order
    assert [r["index"] for r in rows] == list(range(200))
    assert sorted(r["case"] for r in rows) == sorted(c.key for c in grid.cases())


def test_plots_of_a_results_directory_are_pngs_with_the_reference(sweep_200):
    _, _, table, tmp = sweep_200
    png = tmp / "residual.png"
    residual_plot(table, "h", "vib_amp", [], png)
    heat = tmp / "map.png"
    map_plot(table, "h", "dtau", "vib_amp", ["command=msic"], heat)
    for f in (png, heat):
        head = f.read_bytes()[:24]
        assert head[:8] == b"\x89PNG\r\n\x1a\n"
        width, height = struct.unpack(">II", head[16:24])
        assert width > 300 and height > 300
    with pytest.raises(PlotError, match="no column 'l'"):
        residual_plot(table, "l", "vib_amp", [], tmp / "x.png")
    for bad in ("x.jpg", "x"):
        with pytest.raises(PlotError, match=r"\.png, \.svg or \.pdf"):
            residual_plot(table, "h", "vib_amp", [], tmp / bad)
    svg, pdf = tmp / "residual.svg", tmp / "map.pdf"
    residual_plot(table, "h", "vib_amp", [], svg)
    map_plot(table, "h", "dtau", "vib_amp", ["command=msic"], pdf)
    assert svg.read_text().lstrip().startswith("<?xml") and pdf.read_bytes()[:5] == b"%PDF-"


def test_the_sweep_legend_stands_outside_the_axes_and_rounds_its_numbers(sweep_200):
    _, _, table, _ = sweep_200
    # a curve per (command, other setting): many entries, as in a real sweep
    fig = residual_figure(table, "h", "vib_amp", [])
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    (ax,) = fig.axes
    legend = ax.get_legend()
    box, axes = legend.get_window_extent(renderer), ax.get_window_extent(renderer)
    assert box.x0 >= axes.x1, f"the legend {box} starts right of the axes {axes}"
    for text in legend.get_texts():
        for number in text.get_text().replace(",", " ").split():
            digits = number.replace(".", "").replace("-", "").lstrip("0")
            assert not digits.isdigit() or len(digits) <= 6, text.get_text()


def test_enumerations_come_from_the_model_description(fmu_path, model_description):
    grid = parse_grid(
        {
            "start": {"h": {"linspace": [0.02, 0.03, 5]}, "command": ["msic", "zvd"], "n_modes": [1]},
            "run": {"stop_time": 5.0, "step": 1e-3, "outputs": ["vib_amp", "psi"]},
        },
        fmu_path,
    )
    items = {
        it.name: int(it.value)
        for v in model_description.modelVariables
        if v.name == "command"
        for it in v.declaredType.items
    }
    assert grid.variables["command"].items == items
    cases = list(grid.cases())
    assert len(cases) == 10 and grid.n_cases == 10
    assert [c.values["command"] for c in cases[:2]] == ["msic", "zvd"]
    assert [c.values["h"] for c in cases[::2]] == [0.02, 0.0225, 0.025, 0.0275, 0.03]
    with pytest.raises(GridError, match=r"'bang'.* torb \(1\), msic \(2\)"):
        parse_grid({"start": {"command": ["bang"]}, "run": {"stop_time": 1.0, "outputs": ["psi"]}}, fmu_path)
    with pytest.raises(GridError, match="no variable 'hh'"):
        parse_grid({"start": {"hh": [1.0]}, "run": {"stop_time": 1.0, "outputs": ["psi"]}}, fmu_path)
    with pytest.raises(GridError, match="only parameters and inputs"):
        parse_grid({"start": {"psi": [1.0]}, "run": {"stop_time": 1.0, "outputs": ["psi"]}}, fmu_path)


def test_random_samples_are_seeded_within_bounds_and_keys_are_order_free(fmu_path):
    def grid(seed):
        return parse_grid(
            {
                "start": {"a": {"uniform": [0.25, 0.35], "samples": 16, "seed": seed}, "command": ["torb"]},
                "run": {"stop_time": "T", "step": 0.01, "outputs": ["vib_amp", "max_abs(theta)"]},
            },
            fmu_path,
        )

    a1 = [c.values["a"] for c in grid(7).cases()]
    assert a1 == [c.values["a"] for c in grid(7).cases()]
    assert a1 != [c.values["a"] for c in grid(8).cases()]
    assert all(0.25 <= a < 0.35 for a in a1) and len(set(a1)) == 16
    c = next(grid(7).cases())
    from crane_sweep.grid import case_key

    assert case_key(dict(reversed(list(c.values.items())))) == c.key
    assert case_key({**c.values, "a": math.nextafter(c.values["a"], 1.0)}) != c.key


def test_a_failing_case_is_recorded_with_its_message(tmp_path, fmu_path, unzipped, model_description):
    # dtau = 0.05 s is infeasible (MODEL.md §7 Table 2: 0.24 s is the smallest feasible step);
    # the next case runs on the same instance after fmi2Reset from its error state.
    start = {"dtau": [0.05, 0.3], "command": ["msic"]}
    run = {"stop_time": "T", "step": 0.01, "outputs": ["vib_amp", "max_abs(delta)"]}
    grid = parse_grid({"start": start, "run": run}, fmu_path)
    s = run_sweep(grid, fmu_path, tmp_path / "r.parquet", n_workers=1, batch_size=2, progress=False)
    assert (s.ran, s.failed) == (2, 1)
    bad, good = read_results(tmp_path / "r.parquet").to_pylist()
    assert "fmi2ExitInitializationMode" in bad["error"] and "dtau = 0.05" in bad["error"], bad["error"]
    assert "a_max = 0.9" in bad["error"] and "0.24" in bad["error"], bad["error"]
    assert bad["vib_amp"] is None and bad["max_abs_delta"] is None
    assert (bad["status"], bad["arrived"], bad["residual"]) == ("failed", None, None)
    assert good["error"] == "" and (good["status"], good["arrived"]) == ("ok", True)
    e = serial(unzipped, model_description, [{"dtau": 0.3, "command": "msic"}], "T", 0.01, run["outputs"])[0]
    assert (good["vib_amp"], good["max_abs_delta"]) == (e["vib_amp"], e["max_abs_delta"])


def test_one_instance_runs_every_case_with_reset(unzipped, model_description, fmu_path):
    from crane_sweep.unit import CaseRunner

    grid = parse_grid(
        {
            "start": {"dtau": [0.3, 0.05, 0.24], "command": ["msic"], "h": [0.025, 0.05]},
            "run": {"stop_time": "T", "step": 0.01, "outputs": ["vib_amp", "max_abs(theta)", "steps"]},
        },
        fmu_path,
    )
    runner = CaseRunner(unzipped)
    component = runner.fmu.component
    try:
        got = [runner.run(c.values, grid.variables, grid.outputs, "T", 0.01) for c in grid.cases()]
        assert runner.fmu.component == component and runner.cases_run == 6
    finally:
        runner.close()
    assert [f["status"] for _, f in got] == ["ok" if not f["error"] else "failed" for _, f in got]
    got = [(r, f["error"]) for r, f in got]
    cases = [c.values for c in grid.cases()]
    ok = [c for c, (_, err) in zip(cases, got) if not err]
    assert [c["dtau"] for c in cases if c not in ok] == [0.05, 0.05]
    expected = serial(unzipped, model_description, ok, "T", 0.01, ["vib_amp", "max_abs(theta)", "steps"])
    assert [r for r, err in got if not err] == [{**e, "steps": float(e["steps"])} for e in expected]
    # MODEL.md §4: the MSIC has 2n + 3 = 5 steps for one mode
    assert all(r["steps"] == 5.0 for r, err in got if not err)


def test_the_command_line_refuses_bad_grids_with_the_reason(tmp_path, fmu_path):
    bad = write_grid(tmp_path / "bad.toml", {"h": [0.02]}, {"stop_time": -1.0, "outputs": ["psi"]})
    r = cli(bad, "--fmu", fmu_path, "--out", tmp_path / "o.parquet", timeout=60)
    assert r.returncode == 2 and "stop_time = -1.0" in r.stderr, r.stderr
    r = cli(bad, "--fmu", tmp_path / "missing.fmu", "--out", tmp_path / "o.parquet", timeout=60)
    assert r.returncode == 2 and "cannot read the unit" in r.stderr, r.stderr
    good = write_grid(tmp_path / "good.toml", {"h": [0.02]}, {"stop_time": 1.0, "outputs": ["psi"]})
    (tmp_path / "file.parquet").write_text("")
    r = cli(good, "--fmu", fmu_path, "--out", tmp_path / "file.parquet", timeout=60)
    assert r.returncode == 2 and "not a results directory" in r.stderr, r.stderr


def test_a_results_directory_of_other_run_settings_is_refused(tmp_path, fmu_path):
    from crane_sweep import ResultStore, StoreError

    def grid(step):
        return parse_grid({"start": {"h": [0.02]}, "run": {"stop_time": 1.0, "step": step, "outputs": ["psi"]}},
                          fmu_path)

    store = ResultStore(tmp_path / "r.parquet", grid(1e-3))
    case = next(grid(1e-3).cases())
    store.write([{"case": case.key, "index": 0, "h": 0.02, "psi": 1.0, "error": ""}])
    (tmp_path / "r.parquet" / "part-000000001-cut.parquet").write_bytes(b"PAR1")  # a file cut short
    again = ResultStore(tmp_path / "r.parquet", grid(1e-3))  # the same settings: a restart
    assert again.done_keys() == {case.key}
    assert [f.name for f in again.parts()] == [store.parts()[0].name]
    with pytest.raises(StoreError, match="step"):
        ResultStore(tmp_path / "r.parquet", grid(1e-2))


def cli(*args, timeout):
    return subprocess.run([str(BIN / "crane-sweep"), *map(str, args)], capture_output=True, text=True,
                          timeout=timeout)


def test_a_sweep_killed_halfway_and_restarted_has_every_case_once(tmp_path, fmu_path):
    start = {"h": {"linspace": [0.02, 0.03, 15]}, "command": ["msic", "torb", "zv", "zvd"]}
    run = {"stop_time": 5.0, "step": 1e-3, "outputs": ["vib_amp", "max_abs(delta)", "max_abs(theta)"]}
    path = write_grid(tmp_path / "grid.toml", start, run)
    out = tmp_path / "results.parquet"
    args = [path, "--fmu", fmu_path, "--out", out, "--workers", 2, "--batch-size", 2, "--no-progress"]
    # its own session: the kill takes the client and the worker processes it started
    p = subprocess.Popen([str(BIN / "crane-sweep"), *map(str, args)], start_new_session=True,
                         stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        deadline = time.monotonic() + 180
        while not list(out.glob("part-*.parquet")):
            assert p.poll() is None, "the sweep ended before writing a batch"
            assert time.monotonic() < deadline, "no batch written within 180 s"
            time.sleep(0.02)
    finally:
        try:
            os.killpg(p.pid, signal.SIGKILL)
        except ProcessLookupError:  # the group is gone already (the assertion above says why)
            pass
        p.wait(timeout=60)
    before = sum(pq.read_metadata(f).num_rows for f in out.glob("part-*.parquet"))
    assert 0 < before < 60, before
    again = cli(*args, timeout=300)
    assert again.returncode == 0, again.stderr
    assert f"{60 - before} run now (0 failed), {before} already in" in again.stderr, again.stderr
    rows = read_results(out).to_pylist()
    grid = parse_grid({"start": start, "run": run}, fmu_path)
    assert sorted(r["case"] for r in rows) == sorted(c.key for c in grid.cases())
    assert sorted(r["index"] for r in rows) == list(range(60))
    assert all(r["error"] == "" and math.isfinite(r["vib_amp"]) and math.isfinite(r["max_abs_delta"]) for r in rows)
    # a third run has nothing left to do
    third = cli(*args, timeout=120)
    assert third.returncode == 0 and "0 run now" in third.stderr and "60 already in" in third.stderr


def test_a_scheduler_and_two_workers_as_separate_processes_on_loopback(tmp_path, fmu_path, unzipped,
                                                                       model_description):
    from distributed import Client

    sched_file = tmp_path / "scheduler.json"
    procs = []
    logs = []

    def start(*cmd):
        log = open(tmp_path / f"proc{len(procs)}.log", "w")
        logs.append(log)
        procs.append(subprocess.Popen([str(BIN / "dask"), *map(str, cmd)], stdout=log, stderr=subprocess.STDOUT))

    try:
        start("scheduler", "--host", "127.0.0.1", "--port", "0", "--no-dashboard", "--scheduler-file", sched_file)
        deadline = time.monotonic() + 120
        address = None
        while address is None:
            assert procs[0].poll() is None, (tmp_path / "proc0.log").read_text()
            assert time.monotonic() < deadline, "the scheduler wrote no address within 120 s"
            try:  # the file may exist before its JSON is complete
                address = json.loads(sched_file.read_text())["address"]
            except (OSError, ValueError, KeyError):
                time.sleep(0.1)
        assert address.startswith("tcp://127.0.0.1:")
        for k in range(2):
            start("worker", address, "--nthreads", "1", "--nworkers", "1", "--no-dashboard", "--host", "127.0.0.1",
                  "--local-directory", tmp_path / f"w{k}")
        with Client(address, timeout="60s") as c:
            c.wait_for_workers(2, timeout=120)
        start_values = {"h": [0.025, 0.05], "command": ["msic", "zvd", "torb"], "n_modes": [1, 2]}
        run = {"stop_time": "T", "step": 0.01, "outputs": ["vib_amp", "psi", "max_abs(delta)"]}
        path = write_grid(tmp_path / "grid.toml", start_values, run)
        out = tmp_path / "results.parquet"
        done = cli(path, "--fmu", fmu_path, "--out", out, "--scheduler", address, "--batch-size", 2,
                   "--no-progress", timeout=300)
        assert done.returncode == 0, done.stderr
        assert "12 run now (0 failed)" in done.stderr and "on 2 worker(s)" in done.stderr, done.stderr
        rows = read_results(out).to_pylist()
        cases = [{k: r[k] for k in start_values} for r in rows]
        expected = serial(unzipped, model_description, cases, "T", 0.01, run["outputs"])
        for r, e in zip(rows, expected):
            assert {k: r[k] for k in e} == e
    finally:
        for p in reversed(procs):
            p.terminate()
        for p in reversed(procs):
            try:
                p.wait(timeout=30)
            except subprocess.TimeoutExpired:
                p.kill()
                p.wait(timeout=30)
        for log in logs:
            log.close()


def test_a_stop_time_before_the_move_ends_leaves_no_residual_and_says_so(tmp_path, fmu_path, unzipped,
                                                                         model_description):
    # TORB over d = 0.6 m ends at T = 1/3 + 2 s, over 1.5 m at T = 1/3 + 5 s; a stop time of
    # 4 s is past the first move's end by more than a second and mid-cruise of the second
    stop = 4.0
    t_short, x_short = torb_kinematics(0.6, t=V_F / A_MAX)
    t_long, x_long = torb_kinematics(1.5, t=stop)
    assert stop >= t_short + 1 and stop < t_long
    start = {"d": [0.6, 1.5], "command": ["torb"]}
    run = {"stop_time": stop, "step": 0.01, "outputs": ["vib_amp", "T", "x"]}
    path = write_grid(tmp_path / "grid.toml", start, run)
    out = tmp_path / "r.parquet"
    r = cli(path, "--fmu", fmu_path, "--out", out, "--workers", 1, "--no-progress", timeout=300)
    assert r.returncode == 0, r.stderr
    arrived, short = read_results(out).to_pylist()
    assert abs(arrived["T"] - t_short) < 1e-9 and abs(short["T"] - t_long) < 1e-9, (arrived, short)
    # the long move stopped mid-cruise: x = v_f (t - t_a/2), no residual, the unit's warning kept
    assert short["status"] == "ok" and short["arrived"] is False and short["residual"] is None, short
    assert abs(short["x"] - x_long) < 1e-6, (short["x"], x_long)
    assert "ends before the move does" in short["message"], short["message"]
    assert "ends before the move does" in r.stderr and "1 case(s) did not arrive" in r.stderr, r.stderr
    # the short move arrived at d: its residual is the unit's vib_amp at the move's end T,
    # as a serial run of the same case to T reads it
    assert arrived["status"] == "ok" and arrived["arrived"] is True and arrived["message"] == "", arrived
    assert abs(arrived["x"] - 0.6) < 1e-9, arrived["x"]
    at_end = serial(unzipped, model_description, [{"d": 0.6, "command": "torb"}], "T", 0.01, ["vib_amp"])[0]
    assert arrived["residual"] == at_end["vib_amp"] > 0, (arrived, at_end)
    # and the residual picture never draws the mid-move row
    with pytest.raises(PlotError, match="no successful rows that arrived"):
        residual_plot(read_results(out), "d", "vib_amp", ["d=1.5"], tmp_path / "x.png")


def test_failed_cases_make_the_exit_status_nonzero_and_are_listed_with_their_messages(tmp_path, fmu_path):
    # five of the six fill levels are above the container height H = 0.5 m (SPEC Table 1)
    levels = [0.025, 0.6, 0.7, 0.8, 0.9, 1.0]
    assert [h < H_CONTAINER for h in levels].count(False) == 5
    path = write_grid(tmp_path / "grid.toml", {"h": levels, "command": ["torb"]},
                      {"stop_time": "T", "step": 100.0, "outputs": ["vib_amp", "T"]})
    out = tmp_path / "r.parquet"
    r = cli(path, "--fmu", fmu_path, "--out", out, "--workers", 1, "--no-progress", timeout=300)
    assert r.returncode == 1, (r.returncode, r.stderr)
    assert "6 run now (5 failed)" in r.stderr and "5 case(s) failed:" in r.stderr, r.stderr
    listed = [line for line in r.stderr.splitlines() if line.startswith("  case ")]
    assert len(listed) == 5, r.stderr
    for k, h in enumerate(levels[1:], start=1):
        line = listed[k - 1]
        assert f"case {k} (h = {h}, command = torb): " in line and f"h = {h:g} is not allowed" in line, listed
        assert "0 < h < H = 0.5" in line, listed
    rows = read_results(out).to_pylist()
    assert [row["status"] for row in rows] == ["ok"] + ["failed"] * 5
    for row in rows[1:]:
        assert f"h = {row['h']:g} is not allowed" in row["error"] and "0 < h < H = 0.5" in row["error"], row
        assert row["arrived"] is None and row["residual"] is None and row["vib_amp"] is None, row
    ok = rows[0]
    assert ok["arrived"] is True and ok["residual"] == ok["vib_amp"] and ok["error"] == "", ok
    # a restart runs nothing and still says the results hold failed cases
    again = cli(path, "--fmu", fmu_path, "--out", out, "--no-progress", timeout=120)
    assert again.returncode == 1 and "0 run now" in again.stderr and "5 case(s) failed:" in again.stderr


def test_results_as_csv_have_the_parquet_columns_and_only_complete_files(tmp_path, fmu_path):
    start = {"h": [0.025, 0.6], "command": ["torb", "msic"]}  # h = 0.6 m is above H = 0.5 m
    run = {"stop_time": "T", "step": 0.01, "outputs": ["vib_amp", "psi", "max_abs(delta)"]}
    path = write_grid(tmp_path / "grid.toml", start, run)
    args = ["--fmu", fmu_path, "--workers", 1, "--no-progress"]
    pq_out, csv_out = tmp_path / "r.parquet", tmp_path / "r.csv"
    assert cli(path, *args, "--out", pq_out, timeout=300).returncode == 1
    r = cli(path, *args, "--out", csv_out, timeout=300)
    assert r.returncode == 1 and "4 run now (2 failed)" in r.stderr, r.stderr
    table = read_results(pq_out)
    with open(csv_out, newline="") as f:
        reader = csv.DictReader(f)
        header, rows = reader.fieldnames, list(reader)
    assert header == table.column_names
    assert len(rows) == 4

    def as_text(value):
        if value is None:
            return ""
        if isinstance(value, bool):
            return "true" if value else "false"
        return value if isinstance(value, str) else None

    for text_row, row in zip(rows, table.to_pylist()):
        for name, value in row.items():
            if isinstance(value, float) and not isinstance(value, bool):
                assert float(text_row[name]) == value, (name, text_row[name], value)
            elif isinstance(value, int) and not isinstance(value, bool):
                assert int(text_row[name]) == value, (name, text_row[name], value)
            else:
                assert text_row[name] == as_text(value), (name, text_row[name], value)
    # written under another name and renamed; the working directory is gone
    assert sorted(p.name for p in tmp_path.iterdir()) == ["grid.toml", "r.csv", "r.parquet"]
    # a finished CSV is never extended or overwritten
    again = cli(path, *args, "--out", csv_out, timeout=60)
    assert again.returncode == 2 and "r.csv exists" in again.stderr, again.stderr
    # other extensions are refused with the allowed ones
    for bad in ("r.txt", "results"):
        r = cli(path, *args, "--out", tmp_path / bad, timeout=60)
        assert r.returncode == 2 and ".parquet (a Parquet dataset directory), .csv (a CSV file)" in r.stderr, r.stderr
        assert not (tmp_path / bad).exists()
    # a stopped CSV sweep continues from its working directory: one case already there
    from crane_sweep import ResultStore

    grid = parse_grid({"start": start, "run": run}, fmu_path)
    first = table.to_pylist()[0]
    ResultStore(tmp_path / "s.csv", grid).write([first])
    r = cli(path, *args, "--out", tmp_path / "s.csv", timeout=300)
    assert "3 run now (2 failed), 1 already in" in r.stderr, r.stderr
    assert (tmp_path / "s.csv").read_text() == csv_out.read_text()


def test_the_progress_bar_goes_to_a_terminal_only(tmp_path, fmu_path):
    path = write_grid(tmp_path / "grid.toml", {"command": ["torb"]},
                      {"stop_time": "T", "step": 100.0, "outputs": ["vib_amp"]})
    cmd = [str(BIN / "crane-sweep"), str(path), "--fmu", fmu_path, "--workers", "1"]
    # stderr a pipe (a log, CI): no bar, only the summary
    piped = subprocess.run([*cmd, "--out", str(tmp_path / "a.parquet")], capture_output=True, text=True,
                           timeout=300)
    assert piped.returncode == 0, piped.stderr
    assert "%|" not in piped.stderr and "\r" not in piped.stderr, piped.stderr
    # stderr a terminal: the bar is drawn there, and stdout stays clean
    primary, secondary = pty.openpty()
    # a terminal of 24 x 80 characters, as a window gives it (a new pty reports 0 x 0)
    fcntl.ioctl(secondary, termios.TIOCSWINSZ, struct.pack("HHHH", 24, 80, 0, 0))
    p = subprocess.Popen([*cmd, "--out", str(tmp_path / "b.parquet")], stdin=subprocess.DEVNULL,
                         stdout=subprocess.PIPE, stderr=secondary)
    os.close(secondary)
    seen = b""
    deadline = time.monotonic() + 300
    try:
        while time.monotonic() < deadline:
            ready, _, _ = select.select([primary], [], [], 1.0)
            if ready:
                try:
                    chunk = os.read(primary, 4096)
                except OSError:  # EIO: every writer has closed the terminal
                    break
                if not chunk:
                    break
                seen += chunk
            elif p.poll() is not None:
                break
        assert p.wait(timeout=60) == 0, seen
    finally:
        os.close(primary)
        if p.poll() is None:
            p.kill()
    text = seen.decode(errors="replace")
    assert "crane-sweep: 100%|" in text and "1/1" in text, text
    assert p.stdout.read() == b""
