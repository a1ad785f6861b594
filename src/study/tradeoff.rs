//! The trade-off of the step length (the paper's Fig. 6, MODEL.md §8): a longer
//! `Δτ` lengthens the maneuver (`T = m Δτ + d/v_f` for the MSIC) and calms the
//! liquid during it (smaller Ψ). For each depth, every feasible `Δτ` on the
//! grid from the smallest feasible one up to a bound, with Ψ and its reduction
//! against TORB's.

use super::sweep::{Progress, sweep};
use super::{StudyError, Testbed};
use crate::command::{CommandKind, DesignError, DesignSpec, plan};
use crate::model::{ModelKind, Params};

/// One feasible step length.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TradeoffPoint {
    pub dtau: f64,
    /// Acceleration stage `t_a` and maneuver time `T` \[s\].
    pub accel_end: f64,
    pub duration: f64,
    /// Ψ \[mm\] and `100 (1 − Ψ/Ψ_TORB)`, the reduction against TORB [%].
    pub psi_mm: f64,
    pub reduction_percent: f64,
    /// Residual amplitude (eq. 15) at `T` [-].
    pub residual: f64,
}

/// One depth's curve.
#[derive(Clone, Debug, PartialEq)]
pub struct TradeoffCurve {
    /// Liquid level `h` \[m\].
    pub level: f64,
    /// TORB's `T` \[s\] and Ψ \[mm\] at this depth.
    pub torb_duration: f64,
    pub torb_psi_mm: f64,
    /// Feasible step lengths, increasing.
    pub points: Vec<TradeoffPoint>,
}

/// For each level in `levels` (the rest of the plant from `p`), the MSIC of `spec` at
/// every feasible `Δτ` on `spec.dtau_grid` from the smallest feasible one to `dtau_max`.
pub fn tradeoff(
    p: &Params,
    levels: &[f64],
    spec: &DesignSpec,
    dtau_max: f64,
    kind: ModelKind,
    progress: Progress,
) -> Result<Vec<TradeoffCurve>, StudyError> {
    if spec.command != CommandKind::Msic {
        return Err(StudyError::setting(
            "command",
            spec.command.name(),
            "msic (the command with a step length)",
        ));
    }
    if !(dtau_max.is_finite() && dtau_max > 0.0) {
        return Err(StudyError::setting("dtau_max", dtau_max, "a finite step length > 0 s"));
    }
    let torb_spec = DesignSpec { command: CommandKind::Torb, ..DesignSpec::default() };
    let mut runs = Vec::new();
    let mut curves = Vec::new();
    let mut beds = Vec::new();
    for &level in levels {
        let pl = Params { level, ..p.clone() };
        let bed = Testbed::new(&pl, kind, &format!("h = {level} m"))?;
        let smallest = plan(&pl, &DesignSpec { dtau: 0.0, ..spec.clone() }, &[])
            .map_err(StudyError::design(format!("the MSIC at h = {level} m")))?
            .dtau;
        let first = (smallest / spec.dtau_grid).round() as usize;
        let last = (dtau_max / spec.dtau_grid + 1e-9).floor() as usize;
        let torb = plan(&pl, &torb_spec, &[]).map_err(StudyError::design("the TORB reference"))?;
        let torb_psi = bed.run(&torb.command, &[]).map_err(StudyError::sim("the TORB reference"))?.psi_mm;
        curves.push(TradeoffCurve {
            level,
            torb_duration: torb.command.duration(),
            torb_psi_mm: torb_psi,
            points: Vec::new(),
        });
        let k = curves.len() - 1;
        runs.extend((first..=last.max(first)).map(|i| (k, i as f64 * spec.dtau_grid)));
        beds.push(bed);
    }
    let results = sweep("trade-off", &runs, progress, |&(k, dtau)| {
        let bed: &Testbed = &beds[k];
        let what = format!("dtau = {dtau} s at h = {} m", bed.params().level);
        match plan(bed.params(), &DesignSpec { dtau, ..spec.clone() }, &[]) {
            // A step length whose stages at v_max outrun d is designed at a lower cruise
            // velocity: not a point of this curve, which is at v_f = v_max.
            Ok(design)
                if design.command.kinematics(design.command.accel_end()).0
                    < bed.params().v_max * (1.0 - 1e-9) =>
            {
                Ok(None)
            }
            Ok(design) => {
                let o = bed.run(&design.command, &[]).map_err(StudyError::sim(&what))?;
                Ok(Some(TradeoffPoint {
                    dtau: design.dtau,
                    accel_end: design.command.accel_end(),
                    duration: design.command.duration(),
                    psi_mm: o.psi_mm,
                    reduction_percent: 100.0 * (1.0 - o.psi_mm / curves[k].torb_psi_mm),
                    residual: o.residual,
                }))
            }
            // A step length whose steps exceed a_max, or whose velocity leaves [0, v_f], is not
            // on the curve.
            Err(
                DesignError::Amplitude { .. } | DesignError::Distance { .. } | DesignError::Velocity { .. },
            ) => Ok(None),
            Err(e) => Err(StudyError::design(what)(e)),
        }
    });
    for (&(k, _), r) in runs.iter().zip(results) {
        if let Some(point) = r? {
            curves[k].points.push(point);
        }
    }
    Ok(curves)
}
