// The paper's Figs. 11–12 (MODEL.md §8): the MSIC against the multimode ZV shaper
// (eq. 13) and the time-optimal flexible-body bang–bang command (eq. 14), and
// the standard shapers on TORB, on the paper's comparison case: h/W = 0.1,
// n = 5, negligible damping, a_max = 0.3 m/s², v_f = 1 m/s, d = 5 m.
// `crane run scripts/comparison.rhai --quick` leaves out the standard shapers.

let quick = is_def_var("quick") && quick;
let c = crane(#{ h: 0.025, n: 5, zeta: 0, a_max: 0.3, v_max: 1, d: 5 });
// On the 0.01 s grid no step length is feasible here; a 1 ms grid finds one.
let cases = [
    #{ label: "TORB", command: torb() },
    #{ label: "MSIC", command: msic(#{ dtau_grid: 0.001 }) },
    #{ label: "ZVMM", command: zvmm() },
    #{ label: "TO ZV", command: tozv() },
];
if !quick {
    for s in [zv(), zvd(), ei(), mzv()] { cases.push(#{ label: `${s.kind.to_upper()} on TORB`, command: s }); }
}
let rows = compare(c, cases);
print("The paper's comparison case (h/W = 0.1, n = 5, a_max = 0.3, v_f = 1, d = 5)");
print_table(["label", "T", "t_a", "psi", "residual", "linear_residual", "residual_percent", "peak_accel"], rows);
write_csv(["label", "T", "t_a", "psi_mm", "residual", "linear_residual", "residual_percent", "peak_accel"],
          rows.map(|r| [r.label, r.T, r.t_a, r.psi, r.residual, r.linear_residual, r.residual_percent, r.peak_accel]),
          "comparison.csv");
let runs = cases.filter(|k| ["MSIC", "ZVMM", "TO ZV"].contains(k.label))
                .map(|k| simulate(c, k.command, #{ t_end: 14, dt_out: 0.005, label: k.label }));
plot(runs, "comparison.png", #{ title: "MSIC, ZVMM and TO ZV on the paper's case (Figs. 11-12)" });
rows
