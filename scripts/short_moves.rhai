// Short moves: the maneuver time T against the travel distance d, from 1 mm to 2 m (1 m for robust),
// for the MSIC, TORB, ZVD and the robust command (Table 1 otherwise).
// A move too short for the stages at v_max cruises at a lower v_f: the MSIC's and the
// robust stage's amplitudes scale with v_f, TORB becomes the triangular bang–bang
// (T = 2 sqrt(d / a_max) below v_max² / a_max = 0.1 m), ZVD shapes that TORB.
// The d axis is log10(d / 1 m). `crane run scripts/short_moves.rhai --quick` runs
// 7 distances instead of 25.

let quick = is_def_var("quick") && quick;
let points = if quick { 7 } else { 25 };
// 1e-3 .. top, evenly spaced in log10 d
fn distances(points, top) {
    let out = [];
    for k in 0..points {
        let e = -3.0 + (3.0 + log(top)) * k / (points - 1);
        out.push(10.0 ** e);
    }
    out
}
// robust's stages grow with d / v_max: above about 1.2 m on this rig its program is above the
// design work bound (src/command/bounds.rs) and is refused, so its curve ends at 1 m
let commands = [["MSIC", msic(), 2.0], ["TORB", torb(), 2.0], ["ZVD", zvd(), 2.0], ["robust", robust(), 1.0]];
let rows = [];
let curves = [];
for entry in commands {
    let label = entry[0];
    let x = [];
    let y = [];
    for d in distances(points, entry[2]) {
        let r = design(crane(#{ d: d }), entry[1]);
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
