//! The `crane` command-line tool. Subcommands:
//!
//! - `crane run SCRIPT [--out DIR]`: runs a rhai study script; its files go below DIR.
//! - `crane design [plant and command options] [--json]`: the designed command
//!   (step length, amplitudes, T, Ψ) as a table or JSON.
//! - `crane simulate [options] [--csv FILE] [--plot FILE]`: one move, its
//!   metrics, the sampled response as CSV and the four-panel plot.
//! - `crane fmu [--out PATH] [--platforms linux64,win64] [--linux64-binary PATH]
//!   [--win64-binary PATH] [--write-xml]`: packages `crane.fmu` (default
//!   `target/fmu/crane.fmu`) from the portable Linux library (default
//!   `target/x86_64-unknown-linux-gnu/release/libcrane.so`, built by tools/setup.sh
//!   without the `cli` feature for glibc 2.28) and, when built, the Windows DLL
//!   (`target/x86_64-pc-windows-gnu/release/crane.dll`, tools/build-windows.sh);
//!   `--write-xml` first rewrites the committed `modelDescription/modelDescription.xml`
//!   from the variable table.
//!
//! Plant and command options default to the paper's Table 1 (`Params::default()`,
//! `DesignSpec::default()`).

use clap::{Args, Parser, Subcommand, ValueEnum};
use crane::command::{CommandKind, Decel, DesignSpec, Leg};
use crane::model::{ModelKind, Params};
use crane::report::{format_table, four_panels};
use crane::script::{Host, RunOptions, run_file};
use crane::sim::Tolerances;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "crane",
    version,
    about = "Crane with a sloshing liquid container: shaped commands and the FMI 2.0 unit"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run a rhai script (a study: tables, CSV files, plots).
    Run(RunArgs),
    /// Design a command for one move and print it.
    Design(DesignArgs),
    /// Simulate one move; print its metrics, write CSV and a plot.
    Simulate(SimulateArgs),
    /// Package the FMI 2.0 co-simulation unit crane.fmu.
    Fmu(FmuArgs),
}

#[derive(Args)]
struct RunArgs {
    /// The script (e.g. scripts/table3.rhai).
    script: PathBuf,
    /// Directory for the files the script writes.
    #[arg(long, default_value = "out")]
    out: PathBuf,
    /// Run a study on its reduced grid, as the test suite does (sets `quick` in the script).
    #[arg(long)]
    quick: bool,
}

/// The plant and the move (defaults: Table 1).
#[derive(Args, Clone)]
struct PlantArgs {
    /// Container width W [m].
    #[arg(long = "W", default_value_t = Params::default().width)]
    width: f64,
    /// Container height H [m].
    #[arg(long = "H", default_value_t = Params::default().height)]
    height: f64,
    /// Liquid level h [m] (0 < h < H).
    #[arg(long = "h", default_value_t = Params::default().level)]
    level: f64,
    /// Cable length a [m].
    #[arg(long = "a", default_value_t = Params::default().cable)]
    cable: f64,
    /// Container mass m_c [kg].
    #[arg(long = "m-c", default_value_t = Params::default().m_c)]
    m_c: f64,
    /// Container inertia I_c [kg m²].
    #[arg(long = "I-c", default_value_t = Params::default().i_c)]
    i_c: f64,
    /// Liquid density ρ [kg/m³].
    #[arg(long, default_value_t = Params::default().rho)]
    rho: f64,
    /// Sloshing damping ratio ζ.
    #[arg(long, default_value_t = Params::default().zeta)]
    zeta: f64,
    /// Gravity g [m/s²].
    #[arg(long, default_value_t = Params::default().g)]
    g: f64,
    /// Travel distance d [m].
    #[arg(long = "d", default_value_t = Params::default().distance)]
    distance: f64,
    /// Cruise velocity v_f [m/s].
    #[arg(long, default_value_t = Params::default().v_max)]
    v_max: f64,
    /// Acceleration limit a_max [m/s²].
    #[arg(long, default_value_t = Params::default().a_max)]
    a_max: f64,
    /// Sloshing modes n of the plant.
    #[arg(long = "n", default_value_t = Params::default().n_modes)]
    n_modes: usize,
}

impl PlantArgs {
    fn params(&self) -> Params {
        Params {
            width: self.width,
            height: self.height,
            level: self.level,
            cable: self.cable,
            m_c: self.m_c,
            i_c: self.i_c,
            rho: self.rho,
            zeta: self.zeta,
            g: self.g,
            distance: self.distance,
            v_max: self.v_max,
            a_max: self.a_max,
            n_modes: self.n_modes,
        }
    }
}

/// A command kind by its name (`torb`, `msic`, `sine`, …, `robust`).
fn command_kind(name: &str) -> Result<CommandKind, String> {
    CommandKind::ALL.into_iter().find(|k| k.name() == name).ok_or_else(|| {
        let names: Vec<&str> = CommandKind::ALL.iter().map(|k| k.name()).collect();
        format!("unknown command {name:?}; the commands are {}", names.join(", "))
    })
}

/// `KEY=VALUE` of a design setting (a number, true/false, or text).
fn design_option(s: &str) -> Result<(String, serde_json::Value), String> {
    let (k, v) = s.split_once('=').ok_or_else(|| format!("{s:?}: give KEY=VALUE, e.g. robust_h=0.2"))?;
    let value = serde_json::from_str(v).unwrap_or_else(|_| serde_json::Value::String(v.to_string()));
    Ok((k.trim().to_string(), value))
}

#[derive(Clone, Copy, ValueEnum)]
enum DecelArg {
    Negated,
    Mirrored,
}

/// The command (defaults: the MSIC with the smallest feasible step, negated deceleration).
#[derive(Args, Clone)]
struct CommandArgs {
    /// The command: torb, msic, sine, zvmm, tozv, zv, zvd, zvdd, ei, ei2, mzv or robust.
    #[arg(long, default_value = "msic", value_parser = command_kind)]
    command: CommandKind,
    /// Step length [s] (0: the smallest feasible on --dtau-grid).
    #[arg(long, default_value_t = DesignSpec::default().dtau)]
    dtau: f64,
    /// Grid of the step-length scan [s].
    #[arg(long, default_value_t = DesignSpec::default().dtau_grid)]
    dtau_grid: f64,
    #[arg(long, value_enum, default_value = "negated")]
    decel: DecelArg,
    /// Modes of the design model (0: the plant's).
    #[arg(long, default_value_t = 0)]
    n_design: usize,
    /// Level the command is designed for [m] (0: the plant's).
    #[arg(long, default_value_t = 0.0)]
    h_design: f64,
    /// Cable length the command is designed for [m] (0: the plant's).
    #[arg(long, default_value_t = 0.0)]
    a_design: f64,
    /// Any other design setting, KEY=VALUE (repeatable), e.g. `--option robust_h=0.2`,
    /// `--option spill_max=0.002`, `--option v_tol=0.02`.
    #[arg(long = "option", value_parser = design_option)]
    options: Vec<(String, serde_json::Value)>,
}

impl CommandArgs {
    fn spec(&self) -> Result<DesignSpec, String> {
        let spec = DesignSpec {
            command: self.command,
            dtau: self.dtau,
            dtau_grid: self.dtau_grid,
            decel: match self.decel {
                DecelArg::Negated => Decel::Negated,
                DecelArg::Mirrored => Decel::Mirrored,
            },
            n_design: self.n_design,
            h_design: self.h_design,
            a_design: self.a_design,
            ..DesignSpec::default()
        };
        if self.options.is_empty() {
            return Ok(spec);
        }
        let mut json = serde_json::to_value(&spec).map_err(|e| e.to_string())?;
        for (k, v) in &self.options {
            json[k.as_str()] = v.clone();
        }
        serde_json::from_value(json).map_err(|e| format!("--option: {e}"))
    }
}

#[derive(Args)]
struct DesignArgs {
    #[command(flatten)]
    plant: PlantArgs,
    #[command(flatten)]
    command: CommandArgs,
    /// Print JSON instead of a table.
    #[arg(long)]
    json: bool,
}

#[derive(Clone, Copy, ValueEnum)]
enum ModelArg {
    Nonlinear,
    Linear,
}

#[derive(Args)]
struct SimulateArgs {
    #[command(flatten)]
    plant: PlantArgs,
    #[command(flatten)]
    command: CommandArgs,
    /// Plant equations.
    #[arg(long, value_enum, default_value = "nonlinear")]
    model: ModelArg,
    /// End of the run [s] (default: T + 2 s).
    #[arg(long)]
    t_end: Option<f64>,
    /// Output step [s].
    #[arg(long, default_value_t = 1e-3)]
    dt_out: f64,
    /// Relative tolerance of the integrator.
    #[arg(long, default_value_t = Tolerances::default().rtol)]
    rtol: f64,
    /// Write the sampled response here.
    #[arg(long)]
    csv: Option<PathBuf>,
    /// Draw the four-panel response (PNG) here.
    #[arg(long)]
    plot: Option<PathBuf>,
}

#[derive(Args)]
struct FmuArgs {
    /// Where to write the FMU [default: target/fmu/crane.fmu].
    #[arg(long)]
    out: Option<PathBuf>,
    /// Also rewrite modelDescription/modelDescription.xml (the committed copy) from the table.
    #[arg(long)]
    write_xml: bool,
    /// Platforms to carry binaries for, comma-separated: linux64, win64. Each named one must be
    /// built. [default: linux64, and win64 when target/x86_64-pc-windows-gnu/release/crane.dll
    /// is built and not older than the Linux library]
    #[arg(long)]
    platforms: Option<String>,
    /// The Linux library [default: the portable build,
    /// target/x86_64-unknown-linux-gnu/release/libcrane.so, made by tools/setup.sh].
    #[arg(long, value_name = "PATH")]
    linux64_binary: Option<PathBuf>,
    /// The Windows binary [default: target/x86_64-pc-windows-gnu/release/crane.dll].
    #[arg(long, value_name = "PATH")]
    win64_binary: Option<PathBuf>,
}

fn fmu(args: FmuArgs) -> Result<(), String> {
    if args.write_xml {
        let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("modelDescription/modelDescription.xml");
        let xml = crane::fmi::description::generated();
        if xml != crane::fmi::description::model_description() {
            std::fs::write(&path, &xml).map_err(|e| format!("{}: {e}", path.display()))?;
            // the libraries carry the XML they were built with: they must be built again
            return Err(format!(
                "wrote {}: the variable table changed it; rebuild (bash tools/setup.sh) and package again",
                path.display()
            ));
        }
    }
    use crane::package::Platform;
    let binary = |platform: Platform| -> Result<PathBuf, String> {
        let given = match platform {
            Platform::Linux64 => args.linux64_binary.clone(),
            Platform::Win64 => args.win64_binary.clone(),
        };
        given.map_or_else(|| platform.default_binary().map_err(|e| e.to_string()), Ok)
    };
    let platforms = match &args.platforms {
        Some(list) => crane::package::parse_platforms(list).map_err(|e| e.to_string())?,
        None if args.win64_binary.is_some() => vec![Platform::Linux64, Platform::Win64],
        None => {
            let (platforms, note) = crane::package::default_platforms(&binary(Platform::Linux64)?);
            if let Some(note) = note {
                eprintln!("{note}");
            }
            platforms
        }
    };
    let binaries = platforms
        .iter()
        .map(|&platform| Ok(crane::package::Binary { platform, path: binary(platform)? }))
        .collect::<Result<Vec<_>, String>>()?;
    let out = args.out.unwrap_or_else(crane::package::default_output);
    crane::package::write_fmu(&out, &binaries).map_err(|e| e.to_string())?;
    let names: Vec<&str> = platforms.iter().map(|p| p.name()).collect();
    eprintln!("packaged binaries for {}", names.join(", "));
    println!("{}", out.display());
    Ok(())
}

fn run(args: RunArgs) -> Result<(), String> {
    std::fs::create_dir_all(&args.out).map_err(|e| format!("{}: {e}", args.out.display()))?;
    let host = Host { out_dir: Some(args.out.clone()), on_print: None, progress: true };
    // a study prints and writes its results; its value is not needed here
    let mut scope = rhai::Scope::new();
    scope.push_constant("quick", args.quick);
    let _value = run_file(&args.script, &host, &mut scope).map_err(|e| e.to_string())?;
    Ok(())
}

/// One move over d with the command, simulated on the nonlinear plant for Ψ and the residual.
fn outcome(
    p: &Params,
    spec: &DesignSpec,
    opts: &RunOptions,
) -> Result<crane::script::ScriptResponse, String> {
    crane::script::response::run_native(p, &[Leg::MoveTo { to: p.distance, spec: spec.clone() }], opts)
}

fn design(args: DesignArgs) -> Result<(), String> {
    let p = args.plant.params();
    let spec = args.command.spec()?;
    let x0 = vec![0.0; 2 * p.n_modes + 2];
    let plan = crane::command::plan(&p, &spec, &x0).map_err(|e| e.to_string())?;
    let r = outcome(&p, &spec, &RunOptions::default())?;
    let residual = r.last_residual().map(|(s, t)| 100.0 * s / t);
    if args.json {
        let json = serde_json::json!({
            "dtau": plan.dtau,
            "steps": plan.amplitudes.len(),
            "amplitudes": plan.amplitudes,
            "T": plan.command.duration(),
            "t_a": plan.command.accel_end(),
            "psi_mm": r.psi(),
            "residual_percent_of_torb": residual,
        });
        println!("{}", serde_json::to_string_pretty(&json).map_err(|e| e.to_string())?);
        return Ok(());
    }
    let headers: Vec<String> = ["quantity", "value", "unit"].map(String::from).to_vec();
    let mut rows = vec![
        vec!["dtau".into(), format!("{:.2}", plan.dtau), "s".into()],
        vec!["steps".into(), plan.amplitudes.len().to_string(), "".into()],
        vec!["t_a".into(), format!("{:.4}", plan.command.accel_end()), "s".into()],
        vec!["T".into(), format!("{:.4}", plan.command.duration()), "s".into()],
        vec!["Psi".into(), format!("{:.4}", r.psi()), "mm".into()],
        vec!["residual".into(), residual.map_or("-".into(), |v| format!("{v:.4}")), "% of TORB".into()],
    ];
    for (k, a) in plan.amplitudes.iter().enumerate() {
        rows.push(vec![format!("A_{}", k + 1), format!("{a:.4}"), "m/s²".into()]);
    }
    print!("{}", format_table(&headers, &rows));
    Ok(())
}

fn simulate(args: SimulateArgs) -> Result<(), String> {
    let p = args.plant.params();
    let spec = args.command.spec()?;
    let opts = RunOptions {
        t_end: args.t_end,
        dt_out: args.dt_out,
        model: match args.model {
            ModelArg::Nonlinear => ModelKind::Nonlinear,
            ModelArg::Linear => ModelKind::Linear,
        },
        tolerances: Tolerances { rtol: args.rtol, ..Tolerances::default() },
        ..RunOptions::default()
    };
    let r = outcome(&p, &spec, &opts)?;
    let (shaped, torb) = r.last_residual().unwrap_or((f64::NAN, f64::NAN));
    println!(
        "T = {:.4} s, t_a = {:.4} s, Psi = {:.4} mm, max|delta| = {:.3} mm, max|theta| = {:.3} deg, \
         residual = {shaped:.4e} ({:.3} % of TORB's)",
        r.duration,
        r.t_a,
        r.psi(),
        1e3 * r.response.max_delta(),
        r.response.max_theta().to_degrees(),
        100.0 * shaped / torb
    );
    if let Some(path) = &args.csv {
        crane::report::csv::write_response(path, &r.response)
            .map_err(|e| format!("{}: {e}", path.display()))?;
        eprintln!("wrote {}", path.display());
    }
    if let Some(path) = &args.plot {
        let label = format!("{:?}", spec.command).to_lowercase();
        let title = format!("h = {} m, n = {}, d = {} m", p.level, p.n_modes, p.distance);
        four_panels(path, &title, &[(label, r.response.as_ref())]).map_err(|e| e.to_string())?;
        eprintln!("wrote {}", path.display());
    }
    Ok(())
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Run(args) => run(args),
        Command::Design(args) => design(args),
        Command::Simulate(args) => simulate(args),
        Command::Fmu(args) => fmu(args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("crane: {e}");
            ExitCode::FAILURE
        }
    }
}
