// Short moves: the maneuver time T against the travel distance d, from 1 mm to 2 m,
// for the MSIC, TORB, ZVD and the robust command (Table 1 otherwise).
// A move too short for the stages at v_max cruises at a lower v_f: the MSIC's and the
// robust stage's amplitudes scale with v_f, TORB becomes the triangular bang–bang
// (T = 2 sqrt(d / a_max) below v_max² / a_max = 0.1 m), ZVD shapes that TORB.
// The d axis is log10(d / 1 m). `crane run scripts/short_moves.rhai --quick` runs
// 7 distances instead of 25.

let quick = is_def_var("quick") && quick;
let points = if quick { 7 } else { 25 };
let distances = [];
for k in 0..points {
    // 1e-3 .. 2 m, evenly spaced in log10 d
    let e = -3.0 + (3.0 + log(2.0)) * k / (points - 1);
    distances.push(10.0 ** e);
}
let commands = [["MSIC", msic()], ["TORB", torb()], ["ZVD", zvd()], ["robust", robust()]];
let rows = [];
let curves = [];
for pair in commands {
    let label = pair[0];
    let x = [];
    let y = [];
    for d in distances {
        let r = design(crane(#{ d: d }), pair[1]);
        x.push(log(d));
        y.push(r.T);
        rows.push(#{ command: label, d: d, T: r.T, t_a: r.t_a });
    }
    curves.push(#{ label: label, x: x, y: y, markers: true });
}
plot_curves([#{ title: "maneuver time against travel distance (h/W = 0.1, n = 1)",
                x_label: "log10(d / 1 m)", y_label: "T [s]", curves: curves }],
            "short_moves.png", #{ title: "Short moves: T against d" });
print_table(["command", "d", "T", "t_a"], rows);
write_csv(["command", "d", "T", "t_a"], rows.map(|r| [r.command, r.d, r.T, r.t_a]), "short_moves.csv");
rows
