// The paper's Figs. 9–10: the MSIC on n = 30 modes (dtau = 0.03 s, 63 steps)
// and the smooth sine command (eq. 12) of 6 terms fitted to its steps, both
// run on a plant with 30 modes at h/W = 0.1. The fit reaches v_f at t_a and
// leaves a residual well under 1 % of TORB's (MODEL.md §8).
// `crane run scripts/sine_fit.rhai --quick` runs a smaller plant.

let quick = is_def_var("quick") && quick;
let c = crane(#{ n: if quick { 5 } else { 30 } });
let steps = msic(#{ n_design: 30, dtau: 0.03 });
let smooth = sine();
let d = design(c, smooth);
print(`sine fit of the n = 30 MSIC: ${d.terms.len()} terms, RMS misfit ${d.rms_misfit} m/s², v(t_a) = ${d.v_a} m/s`);
print_table(["A", "omega", "f_hz", "phi"], d.terms);
let runs = [
    simulate(c, steps, #{ t_end: 6, label: "MSIC, n = 30, dtau = 0.03 s" }),
    simulate(c, smooth, #{ t_end: 6, label: "sine fit, M = 6" }),
];
plot(runs, "sine_fit.png", #{ title: "The n = 30 MSIC and its sine fit (Figs. 9-10)" });
let rows = runs.map(|r| #{ label: r.label, T: r.T, t_a: r.t_a, psi: r.psi, max_delta: r.max_delta,
                           residual_percent: r.residual_percent });
print_table(["label", "T", "t_a", "psi", "max_delta", "residual_percent"], rows);
rows.push(#{ label: "fit", terms: d.terms.len(), rms_misfit: d.rms_misfit, v_a: d.v_a, v_f: c.v_max });
rows
