// Beyond the paper: the robust, spill-limited command. Designed for the
// modelled depth, run on plants whose depth (or cable length) is 0.7…1.3 times
// it, against the MSIC of the same stage length t_a = 1.95 s and the standard
// shapers; then Ψ and the peak wave height against the maneuver time T; then
// the robust design for n = 1, 3, 5 modes with its 5 % band and solve time.
// Linear model, as the design (the nonlinear plant differs by well under 1 %).
// `crane run scripts/robust.rhai --quick` runs a reduced grid.

let quick = is_def_var("quick") && quick;
let c = crane();
let ratios = [];
let steps = if quick { 12 } else { 30 };
for k in 0..=steps { ratios.push(0.7 + 0.6 * k / steps); }
let t_a = 1.95;
let msic_peak = simulate(c, msic(#{ dtau: t_a / 5 })).max_delta;
let cases = [
    #{ label: "MSIC, t_a = 1.95 s", command: msic(#{ dtau: t_a / 5 }) },
    #{ label: "robust ±30 % depth, t_a = 1.95 s", command: robust(#{ t_a_target: t_a }) },
    #{ label: "robust, spill 60 % of the MSIC's", command: robust(#{ t_a_target: t_a, spill_max: 0.6 * msic_peak }) },
    #{ label: "robust, fastest within 5 %", command: robust() },
];
if !quick {
    cases.push(#{ label: "robust ±30 % depth and cable", command: robust(#{ t_a_target: t_a, robust_a: 0.3 }) });
    for s in [zv(), zvd(), ei()] { cases.push(#{ label: s.kind.to_upper(), command: s }); }
}
let rows = [];
let panels = [];
for vary in if quick { ["h"] } else { ["h", "a"] } {
    let curves = sensitivity(c, cases, #{ vary: vary, ratios: ratios, model: "linear" });
    for cv in curves {
        let worst = 0.0;
        for p in cv.percent { worst = max(worst, p); }
        rows.push(#{ vary: vary, label: cv.label, t_a: cv.t_a, T: cv.T, band_lo: cv.band_lo, band_hi: cv.band_hi,
                     band_width: cv.band_width, worst: worst });
    }
    panels.push(#{
        title: if vary == "h" { "depth not as modelled" } else { "cable length not as modelled" },
        x_label: if vary == "h" { "h_a / h_m" } else { "a_a / a_m" },
        y_label: "residual [% of TORB]",
        curves: curves.map(|cv| #{ label: cv.label, x: cv.ratio, y: cv.percent, dashed: !cv.label.starts_with("robust") }),
        hline: 5.0, hline_label: "5 % band", y_range: [0.0, 20.0],
    });
}
// Ψ and the peak wave height against T (nominal plant, nonlinear)
let runs = cases.map(|k| simulate(c, k.command, #{ label: k.label }));
let point = |f| runs.map(|r| #{ label: r.label, x: [r.T], y: [f.call(r)], markers: true });
panels.push(#{ title: "calm against fast", x_label: "T [s]", y_label: "Ψ [mm]", curves: point.call(|r| r.psi) });
panels.push(#{ title: "spill against fast", x_label: "T [s]", y_label: "peak |δ| [mm]",
               curves: point.call(|r| 1000.0 * r.max_delta), hline: 600.0 * msic_peak, hline_label: "spill limit" });
plot_curves(panels, "robust.png", #{ title: "Robust, spill-limited commands (Table 1, h/W = 0.1)", layout: [2, 2] });
print_table(["vary", "label", "t_a", "T", "band_lo", "band_hi", "band_width", "worst"], rows);
// the robust design on more modes: its band, worst case and solve time
let modes = [];
for n in if quick { [1, 3] } else { [1, 3, 5] } {
    let cn = crane(#{ n: n });
    let cmd = robust(#{ t_a_target: t_a });
    let d = design(cn, cmd);
    let cv = sensitivity(cn, [cmd], #{ ratios: ratios, model: "linear" })[0];
    modes.push(#{ n: n, steps: d.steps, worst_samples: d.worst_percent, solve_seconds: d.solve_seconds,
                  band_lo: cv.band_lo, band_hi: cv.band_hi });
}
print("robust design at t_a = 1.95 s on n modes (plant with as many)");
print_table(["n", "steps", "worst_samples", "solve_seconds", "band_lo", "band_hi"], modes);
write_csv(["vary", "label", "t_a", "T", "band_lo", "band_hi", "band_width", "worst_percent"],
          rows.map(|r| [r.vary, r.label, r.t_a, r.T, r.band_lo, r.band_hi, r.band_width, r.worst]), "robust.csv");
rows + modes
