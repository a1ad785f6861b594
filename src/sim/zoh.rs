//! Exact stepping of the linear model under a piecewise-constant command,
//! segment by segment with the ZOH maps of [`crate::model::Zoh`].

use crate::command::{Command, Shape};
use crate::model::Plant;
pub use crate::model::Zoh;
use nalgebra::DVector;

/// The linear model's state at `t_end` under a piecewise-constant `command` from `x0`,
/// stepped exactly segment by segment. Panics on a smooth (sine) segment.
pub fn linear_state_at(plant: &Plant, command: &Command, x0: &[f64], t_end: f64) -> Vec<f64> {
    let (f, g) = plant.linear_matrices();
    let mut x = DVector::from_column_slice(x0);
    let mut t = 0.0;
    for seg in command.segments() {
        if t >= t_end {
            break;
        }
        let Shape::Const(u) = seg.shape else { panic!("ZOH stepping needs a piecewise-constant command") };
        let t1 = seg.end.min(t_end);
        x = Zoh::new(&f, &g, t1 - t).apply(&x, u);
        t = t1;
    }
    if t < t_end {
        x = Zoh::new(&f, &g, t_end - t).apply(&x, 0.0);
    }
    x.as_slice().to_vec()
}
