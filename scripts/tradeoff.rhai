// The paper's Fig. 6: the step length trades maneuver time for calm liquid.
// For n = 5 modes and each depth, every feasible dtau from the smallest one
// up: Ψ against T, and Ψ's reduction against TORB's. For the MSIC
// T = 13 dtau + d / v_f (m = 2n + 3 steps, cruise at v_f).
// `crane run scripts/tradeoff.rhai --quick` runs a reduced grid.

let quick = is_def_var("quick") && quick;
let depths = if quick { [0.1, 0.6] } else { [0.1, 0.2, 0.4, 0.6, 0.8] };
let c = crane(#{ n: 5 });
let curves = tradeoff(c, msic(), #{ levels: depths.map(|hw| hw * 0.25), dtau_max: if quick { 0.12 } else { 0.15 } });
let rows = [];
for cv in curves {
    for k in 0..cv.dtau.len() {
        rows.push(#{ hw: cv.h / 0.25, dtau: cv.dtau[k], T: cv.T[k], psi: cv.psi[k], reduction: cv.reduction[k],
                     torb_T: cv.torb_T, torb_psi: cv.torb_psi });
    }
}
plot_curves([
    #{ title: "Ψ against the maneuver time", x_label: "T [s]", y_label: "Ψ [mm]",
       curves: curves.map(|cv| #{ label: `h/W = ${cv.h / 0.25}`, x: cv.T, y: cv.psi }) },
    #{ title: "reduction of Ψ against TORB", x_label: "T [s]", y_label: "1 − Ψ/Ψ_TORB [%]",
       curves: curves.map(|cv| #{ label: `h/W = ${cv.h / 0.25}`, x: cv.T, y: cv.reduction }) },
], "tradeoff.png", #{ title: "Step length trade-off, n = 5 (Fig. 6)" });
print_table(["hw", "dtau", "T", "psi", "reduction", "torb_T", "torb_psi"], rows);
write_csv(["hw", "dtau", "T", "psi_mm", "reduction_percent", "torb_T", "torb_psi_mm"],
          rows.map(|r| [r.hw, r.dtau, r.T, r.psi, r.reduction, r.torb_T, r.torb_psi]), "tradeoff.csv");
rows
