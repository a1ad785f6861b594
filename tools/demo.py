"""Runs the default maneuver through crane.fmu with FMPy and prints what a user
looks at first: the maneuver time T, Ψ, and the residual vibration next to the
unshaped (TORB) move. Extra arguments are start values: name value ...

The residual is the one every interface reports (docs/MODEL.md §6): vib_amp
(eq. 15) at the end T of each move, the shaped command's at its T, TORB's at
its own T. Read at one common stop time instead, the two would have decayed
for different lengths of time (the damped slosh part decays, the undamped
swing part does not), and the ratio would depend on that stop time."""

import sys

from fmpy import read_model_description, simulate_fmu

fmu = sys.argv[1]
extra = sys.argv[2:]
start = {extra[i]: float(extra[i + 1]) for i in range(0, len(extra), 2)}
md = read_model_description(fmu)
out = ["x", "v", "T", "t_a", "dtau_used", "steps", "psi", "vib_amp", "theta", "delta"]
STOP = 6.0


def run(values):
    res = simulate_fmu(fmu, start_values=values, stop_time=STOP, output_interval=1e-3, output=out)
    end = res[-1]
    # a second run that stops exactly at T (FMPy takes a short last step): vib_amp there
    at_t = simulate_fmu(fmu, start_values=values, stop_time=float(end["T"]), output_interval=1e-3, output=out)
    return end, at_t[-1], abs(res["delta"]).max(), abs(res["theta"]).max()


shaped, shaped_t, shaped_delta, shaped_theta = run(start)
torb, torb_t, torb_delta, torb_theta = run({**start, "command": 1})
print(f"crane.fmu ({md.generationTool or 'crane'}), Table 1 data, stop time {STOP:g} s, output every 1 ms")
print(f"{'':>12} {'T [s]':>8} {'Psi [mm]':>9} {'max|delta| [mm]':>16} {'max|theta| [deg]':>17} {'residual at T':>14}")
for name, end, at_t, d, th in [("MSIC", shaped, shaped_t, shaped_delta, shaped_theta),
                               ("TORB", torb, torb_t, torb_delta, torb_theta)]:
    print(f"{name:>12} {end['T']:8.3f} {end['psi']:9.3f} {1e3 * d:16.3f} {th * 57.29577951308232:17.3f} "
          f"{at_t['vib_amp']:14.3e}")
print(f"MSIC: {int(shaped['steps'])} steps of dtau = {shaped['dtau_used']:g} s, t_a = {shaped['t_a']:.2f} s; "
      f"residual vibration {100 * shaped_t['vib_amp'] / torb_t['vib_amp']:.4f} % of TORB's "
      f"(eq. 15 at the end T of each move); jib at x = {shaped['x']:.6f} m")
