// The shortest MSIC maneuver at h/W = 0.1 for n = 1, 3, 5, 7 sloshing modes
// (the command is designed on, and the plant run with, the same n). More modes
// take more steps (m = 2n + 3) of a shorter length.

let rows = [];
for n in [1, 3, 5, 7] {
    let c = crane(#{ h: 0.025, n: n });
    let cmd = msic();
    let d = design(c, cmd);
    let r = simulate(c, cmd);
    rows.push(#{ n: n, steps: d.steps, dtau: d.dtau, t_a: d.t_a, T: d.T, psi: r.psi,
                 residual_percent: r.residual_percent });
}
print("Shortest maneuver at h/W = 0.1 (negated deceleration)");
print_table(["n", "steps", "dtau", "t_a", "T", "psi", "residual_percent"], rows);
write_csv(["n", "steps", "dtau", "t_a", "T", "psi_mm", "residual_percent"],
          rows.map(|r| [r.n, r.steps, r.dtau, r.t_a, r.T, r.psi, r.residual_percent]), "modes.csv");
rows
