// The paper's Fig. 8: a command designed on fewer sloshing modes than the
// plant has. The plant here has 15 modes; the MSIC is designed on n_design of
// them. The residual (eq. 15, in percent of TORB's) falls as n_design nears 15,
// where only the nonlinearity is left.
// `crane run scripts/unmodelled.rhai --quick` runs a reduced grid.

let quick = is_def_var("quick") && quick;
let n_plant = if quick { 5 } else { 15 };
let c = crane(#{ n: n_plant });
let designs = if quick { [1, 5] } else { [1, 2, 3, 5, 10, 15] };
let rows = unmodelled_modes(c, msic(), designs);
print(`MSIC designed on n_design modes, run on a plant with ${n_plant} (h/W = 0.1)`);
print_table(["n_design", "dtau", "t_a", "T", "psi", "residual", "residual_percent"], rows);
write_csv(["n_design", "dtau", "t_a", "T", "psi_mm", "residual", "residual_percent"],
          rows.map(|r| [r.n_design, r.dtau, r.t_a, r.T, r.psi, r.residual, r.residual_percent]), "unmodelled.csv");
let runs = [simulate(c, torb(), #{ t_end: 6, label: "TORB" })];
for n in [designs[0], designs[designs.len() - 1]] {
    runs.push(simulate(c, msic(#{ n_design: n }), #{ t_end: 6, label: `MSIC on n_design = ${n}` }));
}
plot(runs, "unmodelled.png", #{ title: `Commands designed on fewer modes, plant with n = ${n_plant} (Fig. 8)` });
rows
