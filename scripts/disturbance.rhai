// The paper's Fig. 14: the move starts with the container already swinging
// (θ_0 from −2° to 2°) or sloshing (q_1(0) up to 10 % of h). The MSIC designed
// from rest leaves that free oscillation; re-planned from the known initial
// state (MODEL.md §4) it cancels it. Residual amplitudes (eq. 15) at the end of the
// command, with TORB's from the same state in the table (about 0.9, off the
// plot's scale).
// `crane run scripts/disturbance.rhai --quick` runs a reduced grid.

let quick = is_def_var("quick") && quick;
let c = crane();
let thetas = if quick { [-2, 0, 2] } else { [-2.0, -1.5, -1.0, -0.5, 0.0, 0.5, 1.0, 1.5, 2.0] };
let slosh = if quick { [0, 0.1] } else { [0.0, 0.025, 0.05, 0.075, 0.1] };
let rows = initial_disturbance(c, msic(), #{ theta_0: thetas, q1_0: slosh });
// the first rows are the swing cases, the rest the slosh cases
let swing = rows.extract(0, thetas.len());
let sloshing = rows.extract(thetas.len());
let curves = |rs, x| [
    #{ label: "MSIC designed from rest", x: rs.map(x), y: rs.map(|r| r.residual) },
    #{ label: "MSIC re-planned from the initial state", x: rs.map(x), y: rs.map(|r| r.replanned) },
    #{ label: "the initial state itself", x: rs.map(x), y: rs.map(|r| r.initial), dashed: true },
];
plot_curves([
    #{ title: "initial swing", x_label: "θ_0 [deg]", y_label: "residual amplitude (eq. 15) [-]",
       curves: curves.call(swing, |r| r.theta_0) },
    #{ title: "initial slosh", x_label: "q_1(0) / h", y_label: "residual amplitude (eq. 15) [-]",
       curves: curves.call(sloshing, |r| r.q1_0) },
], "disturbance.png", #{ title: "Initial disturbance, h/W = 0.1 (Fig. 14)" });
print_table(["theta_0", "q1_0", "initial", "residual", "replanned", "torb_residual"], rows);
write_csv(["theta_0_deg", "q1_0_over_h", "initial", "residual", "replanned", "torb_residual"],
          rows.map(|r| [r.theta_0, r.q1_0, r.initial, r.residual, r.replanned, r.torb_residual]),
          "disturbance.csv");
rows
