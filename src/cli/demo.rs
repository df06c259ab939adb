//! `towerwse demo`: the paper end to end on the default turbine.

use std::path::PathBuf;

/// Arguments of `demo`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Folder for everything the demo writes.
    #[arg(long, default_value = "demo-output")]
    out_dir: PathBuf,
    /// Built-in turbine name or turbine file.
    #[arg(long, default_value = "windpact-1.5mw")]
    turbine: String,
    /// Shorter records: a quick look in well under a minute.
    #[arg(long)]
    quick: bool,
    /// Standard deviation of the deflection sensor noise added to the FMU's input [m]
    /// (0: the exact simulated deflection).
    #[arg(long, default_value_t = crate::demo::DEFLECTION_NOISE_M)]
    deflection_noise: f64,
}

/// Run the demo.
pub fn run(a: Args) -> Result<(), super::CliError> {
    crate::demo::run(&crate::demo::DemoOptions {
        out_dir: a.out_dir,
        turbine: a.turbine,
        quick: a.quick,
        deflection_noise_std_m: a.deflection_noise,
    })
}
