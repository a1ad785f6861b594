// The paper's Fig. 7: the force of the liquid on the container wall (eq. 11)
// during and after the move, TORB against the MSIC, at h/W = 0.1 and 0.4.
// After the move (t > T) what oscillates is the residual; its peak is reported.
// `crane run scripts/wall_force.rhai --quick` runs a reduced grid.

let quick = is_def_var("quick") && quick;
let depths = if quick { [0.1] } else { [0.1, 0.4] };
let rows = [];
let panels = [];
for hw in depths {
    let runs = wall_force(crane(#{ h: hw * 0.25 }), [#{ label: "TORB", command: torb() }, #{ label: "MSIC", command: msic() }]);
    for w in runs {
        rows.push(#{ hw: hw, command: w.label, T: w.T, peak: w.peak, residual_peak: w.residual_peak });
    }
    panels.push(#{ title: `h/W = ${hw}`, x_label: "time [s]", y_label: "wall force F [N/m]",
                   curves: runs.map(|w| #{ label: w.label, x: w.t, y: w.force }) });
}
plot_curves(panels, "wall_force.png", #{ title: "Force of the liquid on the wall (Fig. 7)", layout: [depths.len(), 1] });
print_table(["hw", "command", "T", "peak", "residual_peak"], rows);
write_csv(["hw", "command", "T", "peak", "residual_peak"],
          rows.map(|r| [r.hw, r.command, r.T, r.peak, r.residual_peak]), "wall_force.csv");
rows
