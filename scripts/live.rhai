// Live shaping: the jib follows a target that changes while the load moves, and an
// operator's speed demand, each against TORB over the same displacement (Table 1's
// plant, nonlinear model).
//
// target(): at each new target the move is re-planned from the simulated state (jib
// position and velocity, swing and slosh) to rest at the target: the shortest plan on
// the dtau_grid grid within a_max and v_max that brings the linear design model to rest;
// while it moves, every replan_interval (1 s) it is re-planned from the simulated state
// to the same target, which corrects the nonlinear plant's drift from that model.
// joystick(): the demand is limited to v_max, ramped at a_max and convolved with ZVD on
// the coupled frequencies, sample by sample.

let c = crane();
let rows = [];

// a target changed twice in mid-move: 0.6 m, then 0.3 m at 1 s, then 1.2 m at 2 s
let targets = [[0, 0.6], [1.0, 0.3], [2.0, 1.2]];
let live = simulate(c, target(), #{ x_target: targets, t_end: 14, dt_out: 0.005, label: "target re-planned at 1 s and 2 s" });
let torb_t = simulate(crane(#{ d: 1.2 }), torb(), #{ t_end: 14, dt_out: 0.005, label: "TORB over 1.2 m" });
plot([live, torb_t], "live_target.png", #{ title: "A target changed twice in mid-move (0.6, 0.3, 1.2 m) against TORB" });
for w in live.warnings { print(w); }
let n = live.len - 1;
rows.push(#{ run: "target", x_end: live["x"][n], target: 1.2, v_end: live["v"][n],
             replans: live.legs.len(), T: live.T,
             residual: live.residual, residual_torb: live.residual_torb, residual_percent: live.residual_percent });

// a joystick session: 0.5 m/s (limited to v_max = 0.3) for 4 s, released, -0.2 m/s for 3 s, released
let demand = [[0, 0.5], [4, 0], [5, -0.2], [8, 0]];
let stick = simulate(c, joystick(#{ live_shaper: "zvd" }), #{ v_demand: demand, dt_out: 0.005, label: "joystick, ZVD" });
let n = stick.len - 1;
let d = stick["x"][n];
let torb_j = simulate(crane(#{ d: d }), torb(), #{ t_end: stick["time"][n], dt_out: 0.005, label: `TORB over ${d} m` });
plot([stick, torb_j], "live_joystick.png", #{ title: "A joystick session shaped by ZVD against TORB" });
rows.push(#{ run: "joystick", x_end: d, target: 0.6, v_end: stick["v"][n],
             replans: 0, T: stick.T,
             residual: stick.residual, residual_torb: stick.residual_torb, residual_percent: stick.residual_percent });

print("Live runs: where they end and the residual next to TORB's over the same displacement");
print_table(["run", "x_end", "target", "v_end", "replans", "T", "residual", "residual_torb", "residual_percent"], rows);
rows
