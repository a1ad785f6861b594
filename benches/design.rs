//! Every command's design, `command = auto` included, on cranes of the envelope: the paper's
//! rig (Table 1), the same rig with five sloshing modes, and an 8 m gantry crane carrying a
//! 2 m tank (15 m move at 1 m/s, 0.3 m/s²). `auto` and `robust` are designed over a fill
//! range of ±20 % (7 plants). A command a crane refuses
//! (its design bound, or no design there) is named on stderr and left out.

use crane::command::{COMMANDS, CommandKind, DesignSpec, plan};
use crane::model::Params;
use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;

fn cranes() -> [(&'static str, Params); 3] {
    let rig = Params::default();
    let gantry = Params {
        cable: 8.0,
        width: 2.0,
        height: 1.5,
        level: 0.6,
        distance: 15.0,
        v_max: 1.0,
        a_max: 0.3,
        n_modes: 2,
        ..Params::default()
    };
    [("paper_rig", rig.clone()), ("paper_rig_5_modes", Params { n_modes: 5, ..rig }), ("gantry_8m", gantry)]
}

fn design(c: &mut Criterion) {
    let mut g = c.benchmark_group("design");
    g.sample_size(10);
    for (name, p) in cranes() {
        for e in &COMMANDS {
            let spec = match e.kind {
                CommandKind::Auto | CommandKind::Robust => {
                    DesignSpec { command: e.kind, robust_h: 0.2, ..DesignSpec::default() }
                }
                kind => DesignSpec { command: kind, ..DesignSpec::default() },
            };
            if let Err(why) = plan(&p, &spec, &[]) {
                eprintln!("design/{name}/{}: refused: {why}", e.name);
                continue;
            }
            g.bench_function(format!("{name}/{}", e.name), |b| {
                b.iter(|| plan(black_box(&p), &spec, &[]).unwrap())
            });
        }
    }
    g.finish();
}

criterion_group!(benches, design);
criterion_main!(benches);
