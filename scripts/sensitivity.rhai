// The paper's Fig. 13: robustness to an error in the liquid depth (h_a/h_m)
// or the cable length (a_a/a_m). Commands designed for the modelled value run
// on plants at 0.7…1.3 times it; the residual is in percent of TORB's on the
// same plant, and each curve's 5 % band is reported. MSIC on n_design = 1, 3, 5
// modes at three step lengths (1, 1.25 and 1.5 times the smallest feasible),
// and the standard shapers on the same design model (dashed).
// `crane run scripts/sensitivity.rhai --quick` runs a reduced grid.

let quick = is_def_var("quick") && quick;
let depths = if quick { [0.1, 0.4] } else { [0.1, 0.2, 0.4] };
let varied = if quick { ["h"] } else { ["h", "a"] };
let modes = if quick { [1] } else { [1, 3, 5] };
let factors = [1.0, 1.25, 1.5];
let shapers = if quick { [zv()] } else { [zv(), zvd(), zvdd(), ei(), ei2(), mzv()] };
let ratios = [];
let steps = if quick { 12 } else { 24 };
for k in 0..=steps { ratios.push(0.7 + 0.6 * k / steps); }

let rows = [];
let cases_run = 0;
let started = timestamp();
for hw in depths {
    for vary in varied {
        let c = crane(#{ h: hw * 0.25 });
        let panels = [];
        for n in modes {
            let smallest = design(c.updated(#{ n: n }), msic()).dtau;
            let cases = [];
            for f in factors {
                let dtau = round(f * smallest * 100.0) / 100.0;
                cases.push(#{ label: `MSIC dtau = ${dtau} s`, command: msic(#{ n_design: n, dtau: dtau }) });
            }
            for s in shapers {
                cases.push(#{ label: s.kind.to_upper(), command: s.updated(#{ n_design: n }) });
            }
            let curves = sensitivity(c, cases, #{ vary: vary, ratios: ratios });
            cases_run += (curves.len() + 1) * ratios.len();
            for cv in curves {
                rows.push(#{ hw: hw, vary: vary, label: cv.label, n_design: n, t_a: cv.t_a, T: cv.T,
                             band_lo: cv.band_lo, band_hi: cv.band_hi, band_width: cv.band_width,
                             band_open: cv.band_open, at_1: cv.percent[steps / 2] });
            }
            panels.push(#{
                title: `designed on n = ${n} modes`,
                x_label: if vary == "h" { "h_a / h_m" } else { "a_a / a_m" },
                y_label: "residual [% of TORB]",
                curves: curves.map(|cv| #{ label: cv.label, x: cv.ratio, y: cv.percent, dashed: cv.command != "msic" }),
                hline: 5.0, hline_label: "5 % band",
                y_range: [0.0, 40.0],
            });
        }
        let what = if vary == "h" { "liquid depth" } else { "cable length" };
        plot_curves(panels, `sensitivity_${vary}_hw${hw}.png`,
                    #{ title: `Sensitivity to the ${what}, h/W = ${hw} (Fig. 13)` });
    }
}
let seconds = started.elapsed;
print(`${cases_run} runs in ${seconds} s (${cases_run / seconds} runs/s)`);
print_table(["hw", "vary", "n_design", "label", "t_a", "band_lo", "band_hi", "band_width", "at_1"], rows);
write_csv(["hw", "vary", "n_design", "label", "t_a", "T", "band_lo", "band_hi", "band_width", "band_open"],
          rows.map(|r| [r.hw, r.vary, r.n_design, r.label, r.t_a, r.T, r.band_lo, r.band_hi, r.band_width, r.band_open]),
          "sensitivity.csv");
rows
