//! The study functions (crate::study) against physics: exact identities of
//! the linear model (superposition, exact cancellation at the design point,
//! T = m Δτ + d/v_f) and the properties MODEL.md §8 and the paper state.

mod common;
use common::*;
use crane::command::{CommandKind, DesignSpec, ShaperKind, plan};
use crane::model::{ModelKind, Params};
use crane::study::{Progress, Varied, disturbance, sensitivity, tradeoff, unmodelled_modes, wall_force};

fn ratios() -> Vec<f64> {
    (0..=24).map(|k| 0.7 + 0.025 * k as f64).collect()
}

fn msic_at(dtau: f64) -> (String, DesignSpec) {
    (format!("MSIC {dtau}"), DesignSpec { dtau, ..DesignSpec::default() })
}

#[test]
fn sensitivity_is_exact_at_the_design_point_of_the_linear_model() {
    let base = params(0.025, 3);
    let cases = [
        msic_at(0.0),
        ("ZVMM".to_string(), DesignSpec { command: CommandKind::Zvmm, ..DesignSpec::default() }),
        (
            "ZVD".to_string(),
            DesignSpec { command: CommandKind::Shaped(ShaperKind::Zvd), ..DesignSpec::default() },
        ),
    ];
    for varied in [Varied::Level, Varied::Cable] {
        let curves =
            sensitivity(&base, varied, &[0.8, 1.0, 1.2], &cases, ModelKind::Linear, Progress::Hidden)
                .unwrap();
        for c in &curves {
            let at_one = c.points[1];
            assert!(at_one.percent < 1e-6, "{} on {varied:?}: {} % at ratio 1", c.label, at_one.percent);
            // away from it the modelling error leaves a residual
            assert!(c.points[0].percent > 1e-3 && c.points[2].percent > 1e-3, "{}: {:?}", c.label, c.points);
        }
    }
}

#[test]
fn msic_band_widens_with_t_a_and_is_wider_for_deep_liquid() {
    // the paper's Fig. 13 at h/W = 0.1 and 0.4, n = 1, three command lengths
    let width = |h: f64, dtau: f64| {
        let c = sensitivity(
            &params(h, 1),
            Varied::Level,
            &ratios(),
            &[msic_at(dtau)],
            ModelKind::Nonlinear,
            Progress::Hidden,
        )
        .unwrap();
        c[0].band.map_or(0.0, |b| b.width())
    };
    let shallow: Vec<f64> = [0.24, 0.30, 0.36].iter().map(|&d| width(0.025, d)).collect();
    assert!(shallow[0] < shallow[1] && shallow[1] < shallow[2], "{shallow:?}");
    let deep: Vec<f64> = [0.20, 0.25, 0.30].iter().map(|&d| width(0.1, d)).collect();
    for (s, d) in shallow.iter().zip(&deep) {
        assert!(d > s, "deep {deep:?} against shallow {shallow:?}");
    }
}

#[test]
fn disturbance_superposes_on_the_linear_model_and_replanning_cancels_it() {
    let p = params(0.025, 2);
    let one = 1f64.to_radians();
    let states = [(one, 0.0), (2.0 * one, 0.0), (0.0, 0.05 * p.level), (0.0, 0.1 * p.level)];
    let rows = disturbance(&p, &DesignSpec::default(), &states, ModelKind::Linear, Progress::Hidden).unwrap();
    // the MSIC from rest leaves nothing, so what is left is the free response of x0: linear in x0
    assert_rel("residual(2°)/residual(1°)", rows[1].residual / rows[0].residual, 2.0, 1e-6);
    assert_rel("residual(0.1 h)/residual(0.05 h)", rows[3].residual / rows[2].residual, 2.0, 1e-6);
    for r in &rows {
        assert!(r.replanned < 1e-6 * r.residual, "{r:?}");
        assert!(r.initial > 0.0 && r.residual > 0.0);
    }
    let err = disturbance(
        &p,
        &DesignSpec { command: CommandKind::Shaped(ShaperKind::Zv), ..DesignSpec::default() },
        &states,
        ModelKind::Linear,
        Progress::Hidden,
    )
    .unwrap_err()
    .to_string();
    assert!(err.contains("command") && err.contains("zv") && err.contains("msic"), "{err}");
}

#[test]
fn tradeoff_follows_t_equals_m_dtau_plus_d_over_v() {
    let p = params(0.025, 5);
    let spec = DesignSpec::default();
    let curves = tradeoff(&p, &[0.025, 0.15], &spec, 0.15, ModelKind::Nonlinear, Progress::Hidden).unwrap();
    for c in &curves {
        let smallest = plan(&Params { level: c.level, ..p.clone() }, &spec, &[]).unwrap().dtau;
        assert_close("first dtau is the smallest feasible", c.points[0].dtau, smallest, 1e-12);
        assert_close("TORB T", c.torb_duration, p.distance / p.v_max + p.v_max / p.a_max, 1e-12);
        for pt in &c.points {
            assert_close("T", pt.duration, 13.0 * pt.dtau + p.distance / p.v_max, 1e-9);
            assert!(pt.dtau <= 0.15 + 1e-12);
            assert!(pt.residual < 0.01, "every point is a rest-to-rest MSIC: {pt:?}");
        }
        let (first, last) = (c.points[0], c.points[c.points.len() - 1]);
        assert!(last.psi_mm < first.psi_mm && last.reduction_percent > first.reduction_percent, "{c:?}");
    }
    let err = tradeoff(&p, &[0.025], &spec, -1.0, ModelKind::Linear, Progress::Hidden).unwrap_err();
    assert!(err.to_string().contains("dtau_max"), "{err}");
}

#[test]
fn designing_every_mode_of_the_plant_cancels_it_exactly() {
    let p = params(0.025, 4);
    let rows = unmodelled_modes(&p, &DesignSpec::default(), &[1, 2, 4], ModelKind::Linear, Progress::Hidden)
        .unwrap();
    assert!(rows[2].residual_percent < 1e-6, "{:?}", rows[2]);
    assert!(rows[0].residual_percent > 1e-3 && rows[1].residual_percent > 1e-3, "{rows:?}");
    let err = unmodelled_modes(&p, &DesignSpec::default(), &[5], ModelKind::Linear, Progress::Hidden)
        .unwrap_err()
        .to_string();
    assert!(err.contains("n_design") && err.contains('5'), "{err}");
}

#[test]
fn wall_force_starts_at_zero_and_the_msic_leaves_none() {
    let p = params(0.025, 1);
    let specs = [DesignSpec { command: CommandKind::Torb, ..DesignSpec::default() }, DesignSpec::default()];
    let runs = wall_force(&p, &specs, 6.0, 1e-3, ModelKind::Linear, Progress::Hidden).unwrap();
    for w in &runs {
        assert_eq!(w.force[0], 0.0, "at rest the wall carries no dynamic force");
        assert!(w.peak > 0.0);
    }
    assert!(
        runs[1].residual_peak < 1e-6 * runs[0].residual_peak,
        "{} {}",
        runs[1].residual_peak,
        runs[0].residual_peak
    );
    let err = wall_force(&p, &specs, 1.0, 1e-3, ModelKind::Linear, Progress::Hidden).unwrap_err();
    assert!(err.to_string().contains("t_end"), "{err}");
}
