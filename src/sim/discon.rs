//! A Bladed-style controller library (`DISCON`) in the simulator's loop, called as
//! OpenFAST's ServoDyn calls it.
//!
//! The library exports
//!
//! ```text
//! void DISCON(float *avrSWAP, int *aviFAIL, const char *accINFILE,
//!             const char *avcOUTNAME, char *avcMSG);
//! ```
//!
//! and is called once at start (`avrSWAP[1] = 0`, initialisation: the library reads its
//! input file `accINFILE`), once per controller step (`1`) and once at the end (`−1`).
//! The swap array is filled with the records ServoDyn's `Fill_avrSWAP` fills (record
//! numbers 1-based, as in the Bladed manual; SI units):
//!
//! | record | content | record | content |
//! |---|---|---|---|
//! | 1 | status 0 / 1 / −1 | 2 | time [s] |
//! | 3 | communication interval [s] | 4, 33, 34 | blade pitch [rad] |
//! | 5 | below-rated pitch set-point [rad] | 6, 7 | pitch limits [rad] |
//! | 8, 9 | pitch-rate limits [rad/s] | 10 | 0: pitch position actuator |
//! | 11 | last demanded pitch [rad] | 13 | demanded power [W] |
//! | 14 | shaft power [W] | 15 | electrical power [W] (previous step) |
//! | 16 | optimal-mode gain [N m s²] | 17, 18 | optimal-mode speeds [rad/s] |
//! | 19 | rated generator speed [rad/s] | 20 | generator speed [rad/s] |
//! | 21 | rotor speed [rad/s] | 22 | rated generator torque [N m] |
//! | 23 | generator torque (previous step) [N m] | 24 | yaw error [rad] (0) |
//! | 27 | hub wind speed [m/s] | 28 | 0: collective pitch |
//! | 30-32 | blade-root out-of-plane moments [N m] | 35 | generator contactor (1) |
//! | 37 | nacelle yaw [rad] (0) | 49 | size of `avcMSG` |
//! | 50, 51 | lengths of `accINFILE`, `avcOUTNAME` + 1 | 53, 54 | tower-top accelerations [m/s²] |
//! | 60 | rotor azimuth [rad] | 61 | number of blades |
//! | 62, 63, 64 | logging: channels, first record, `avcOUTNAME` size | 66 | 1001 (platform records) |
//! | 69-71 | blade-root in-plane moments [N m] | 95 | air density [kg/m³] |
//! | 109 | shaft torque [N m] | 110 | rotor thrust [N] |
//! | 129 | size of the swap array | | |
//!
//! The library answers in records 42-44 (blade pitch demands [rad]), 45 (collective pitch
//! demand [rad]), 47 (generator torque demand [N m]) and 35 (contactor). `aviFAIL < 0`
//! is a failure, reported with the library's `avcMSG`; `aviFAIL > 0` a warning, kept in
//! [`Discon::warnings`].
//!
//! This file and the FMI boundary (`cabi`, `fmi2::ffi`, `fmi3::ffi`) are the only places
//! with `unsafe` code:
//! a foreign controller is a foreign C function by nature.

use super::control::{Commands, Measurements, SimError, TurbineControl};
use crate::aero::turbine::Turbine;
use std::ffi::{c_char, c_float, c_int, CString};
use std::path::{Path, PathBuf};

/// Length of the swap array handed to the library (ServoDyn's, with room for the
/// extended interface's records).
pub const SWAP_LEN: usize = 3000;
/// Size of the message buffer `avcMSG` [bytes].
pub const MESSAGE_LEN: usize = 8197;
/// Size of the `avcOUTNAME` buffer [bytes].
pub const OUTNAME_LEN: usize = 16_384;
/// Number of logging channels offered (record 62).
const LOGGING_CHANNELS: usize = 300;
/// First logging record (record 63), 1-based.
const LOGGING_START: usize = 145;

type DisconFn =
    unsafe extern "C" fn(*mut c_float, *mut c_int, *const c_char, *const c_char, *mut c_char);

/// Errors of a controller library.
#[derive(Debug, thiserror::Error)]
pub enum DisconError {
    /// The library file does not exist.
    #[error("controller library {0}: no such file")]
    MissingLibrary(PathBuf),
    /// The library could not be loaded.
    #[error("controller library {path}: cannot load it: {source}")]
    Load {
        /// The library.
        path: PathBuf,
        /// The loader's error.
        source: libloading::Error,
    },
    /// The library has no `DISCON` symbol.
    #[error("controller library {path}: no `DISCON` function: {source}")]
    Symbol {
        /// The library.
        path: PathBuf,
        /// The loader's error.
        source: libloading::Error,
    },
    /// The controller's input file does not exist.
    #[error("controller input file {0}: no such file")]
    MissingInput(PathBuf),
    /// A file the controller input names (ROSCO's `PerfFileName`, resolved as ROSCO
    /// resolves it: relative to the input file) does not exist. ROSCO's Fortran runtime
    /// would end the whole process on it, so it is checked before the library is called.
    #[error(
        "controller input file {input}, line {line}: {key} = \"{value}\": no such file \
         ({resolved}; a relative path is read from the input file's folder)"
    )]
    MissingReferencedFile {
        /// The controller input file.
        input: PathBuf,
        /// Its line (1-based).
        line: usize,
        /// The entry.
        key: &'static str,
        /// The entry's value as written.
        value: String,
        /// Where it was looked for.
        resolved: PathBuf,
    },
    /// A path cannot be handed to C (it holds a NUL byte or is too long).
    #[error("path {0} cannot be passed to the controller (NUL byte or longer than the buffer)")]
    BadPath(PathBuf),
    /// The controller set `aviFAIL < 0`.
    #[error("controller {path} failed at t = {time_s} s (aviFAIL = {code}): {message}")]
    Failed {
        /// The library.
        path: PathBuf,
        /// Simulation time of the failing call [s].
        time_s: f64,
        /// The `aviFAIL` value.
        code: i32,
        /// The library's `avcMSG`.
        message: String,
    },
    /// The controller returned a non-finite demand.
    #[error("controller {path} returned a non-finite {what} ({value}) at t = {time_s} s")]
    NonFinite {
        /// The library.
        path: PathBuf,
        /// Which demand.
        what: &'static str,
        /// Its value.
        value: f32,
        /// Simulation time [s].
        time_s: f64,
    },
    /// The controller was called after its final call.
    #[error("controller {0} was called after its final call")]
    Finished(PathBuf),
}

/// The turbine's fixed parameters ServoDyn hands the library in every call.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct DisconParameters {
    /// Communication interval [s].
    pub dt_s: f64,
    /// Number of blades [1].
    pub blades: usize,
    /// Below-rated pitch set-point [rad].
    pub fine_pitch_rad: f64,
    /// Minimum pitch [rad].
    pub min_pitch_rad: f64,
    /// Maximum pitch [rad].
    pub max_pitch_rad: f64,
    /// Maximum pitch rate (the minimum is its negative) [rad/s].
    pub max_pitch_rate_rad_s: f64,
    /// Rated electrical power [W].
    pub rated_power_w: f64,
    /// Optimal-mode torque gain [N m s²].
    pub optimal_gain_n_m_s2: f64,
    /// Rated generator speed [rad/s].
    pub rated_generator_speed_rad_s: f64,
    /// Rated generator torque [N m].
    pub rated_generator_torque_n_m: f64,
    /// Air density [kg/m³].
    pub air_density_kg_m3: f64,
}

impl DisconParameters {
    /// The parameters of `turbine` for calls every `dt_s` [s].
    pub fn for_turbine(turbine: &Turbine, dt_s: f64) -> DisconParameters {
        let pc = &turbine.pitch_controller;
        let tc = &turbine.torque_controller;
        DisconParameters {
            dt_s,
            blades: turbine.rotor.number_of_blades,
            fine_pitch_rad: turbine.operation.fine_pitch_rad,
            min_pitch_rad: pc.min_pitch_rad,
            max_pitch_rad: pc.max_pitch_rad,
            max_pitch_rate_rad_s: pc.max_pitch_rate_rad_s.unwrap_or(0.1396),
            rated_power_w: turbine.operation.rated_power_w,
            optimal_gain_n_m_s2: tc.optimal_gain_n_m_s2,
            rated_generator_speed_rad_s: tc.rated_generator_speed_rad_s,
            rated_generator_torque_n_m: tc.rated_generator_torque_n_m,
            air_density_kg_m3: turbine.environment.air_density_kg_m3,
        }
    }
}

impl From<&Measurements> for DisconInputs {
    fn from(m: &Measurements) -> DisconInputs {
        DisconInputs {
            time_s: m.time_s,
            pitch_rad: m.pitch_rad,
            generator_speed_rad_s: m.generator_speed_rad_s,
            rotor_speed_rad_s: m.rotor_speed_rad_s,
            generator_torque_n_m: m.generator_torque_n_m,
            electrical_power_w: m.electrical_power_w,
            shaft_power_w: m.aero_torque_n_m * m.rotor_speed_rad_s,
            hub_wind_m_s: m.hub_wind_m_s,
            tower_top_fa_acc_m_s2: m.tower_top_acceleration_m_s2,
            azimuth_rad: m.azimuth_rad,
            root_oop_moment_n_m: m.root_oop_moment_n_m,
            root_ip_moment_n_m: m.root_ip_moment_n_m,
            shaft_torque_n_m: m.aero_torque_n_m,
            thrust_n: m.thrust_n,
        }
    }
}

/// What the turbine measures, handed to the library at each call (SI units).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct DisconInputs {
    /// Simulation time [s].
    pub time_s: f64,
    /// Blade pitch angles [rad].
    pub pitch_rad: [f64; 3],
    /// Generator (high-speed shaft) speed [rad/s].
    pub generator_speed_rad_s: f64,
    /// Rotor speed [rad/s].
    pub rotor_speed_rad_s: f64,
    /// Generator torque applied in the previous step [N m].
    pub generator_torque_n_m: f64,
    /// Electrical power in the previous step [W].
    pub electrical_power_w: f64,
    /// Aerodynamic shaft power [W].
    pub shaft_power_w: f64,
    /// Hub-height wind speed (or what is passed as one) [m/s].
    pub hub_wind_m_s: f64,
    /// Tower-top fore-aft acceleration [m/s²].
    pub tower_top_fa_acc_m_s2: f64,
    /// Rotor azimuth [rad].
    pub azimuth_rad: f64,
    /// Blade-root out-of-plane bending moments [N m].
    pub root_oop_moment_n_m: [f64; 3],
    /// Blade-root in-plane bending moments [N m].
    pub root_ip_moment_n_m: [f64; 3],
    /// Low-speed shaft torque [N m].
    pub shaft_torque_n_m: f64,
    /// Rotor thrust [N].
    pub thrust_n: f64,
}

/// The library's demands.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct DisconOutputs {
    /// Demanded blade pitch angles [rad].
    pub pitch_rad: [f64; 3],
    /// Demanded generator torque [N m].
    pub generator_torque_n_m: f64,
    /// Generator contactor (1: on).
    pub contactor: f64,
}

/// A controller library held loaded, with the shared libraries it needs: copies of the
/// file loaded beside it (one per worker, so that each has its own module variables)
/// find those already loaded by their names, whatever the copy's folder.
#[derive(Debug)]
pub struct PinnedLibrary {
    _library: libloading::Library,
}

impl PinnedLibrary {
    /// Loads `library` and keeps it loaded while the value lives.
    pub fn load(library: &Path) -> Result<PinnedLibrary, DisconError> {
        if !library.is_file() {
            return Err(DisconError::MissingLibrary(library.into()));
        }
        // A library's initialisers run on load: that is what loading a controller means.
        #[allow(unsafe_code)]
        let lib =
            unsafe { libloading::Library::new(library) }.map_err(|source| DisconError::Load {
                path: library.into(),
                source,
            })?;
        Ok(PinnedLibrary { _library: lib })
    }
}

/// A loaded controller library and its swap array.
pub struct Discon {
    path: PathBuf,
    // Keeps the library mapped while `func` is used.
    _library: libloading::Library,
    func: DisconFn,
    swap: Vec<c_float>,
    infile: CString,
    outname: Vec<u8>,
    message: Vec<u8>,
    parameters: DisconParameters,
    started: bool,
    finished: bool,
    last_pitch_command: [f64; 3],
    /// Messages of calls that returned `aviFAIL > 0`.
    pub warnings: Vec<String>,
}

impl std::fmt::Debug for Discon {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Discon")
            .field("path", &self.path)
            .field("infile", &self.infile)
            .field("started", &self.started)
            .field("finished", &self.finished)
            .finish()
    }
}

fn c_path(p: &Path) -> Result<CString, DisconError> {
    CString::new(p.as_os_str().as_encoded_bytes()).map_err(|_| DisconError::BadPath(p.into()))
}

/// The files a controller input names that the library opens while it initialises: ROSCO's
/// rotor performance table `PerfFileName`, a quoted path relative to the input file.
const REFERENCED_FILES: [&str; 1] = ["PerfFileName"];

/// Checks that every file of [`REFERENCED_FILES`] named in `input` exists (an unreadable
/// input is left for the library to report).
fn check_referenced_files(input: &Path) -> Result<(), DisconError> {
    let Ok(text) = std::fs::read_to_string(input) else {
        return Ok(());
    };
    let folder = input.parent().unwrap_or(Path::new(""));
    for (i, l) in text.lines().enumerate() {
        let Some((vals, comment)) = l.split_once('!') else {
            continue;
        };
        let Some(key) = comment
            .split_whitespace()
            .next()
            .and_then(|k| REFERENCED_FILES.iter().find(|r| **r == k))
        else {
            continue;
        };
        let value = vals
            .trim()
            .trim_matches(|c| c == '"' || c == '\'')
            .to_string();
        if value.is_empty() {
            continue;
        }
        let resolved = folder.join(&value);
        if !resolved.is_file() {
            return Err(DisconError::MissingReferencedFile {
                input: input.into(),
                line: i + 1,
                key,
                value,
                resolved,
            });
        }
    }
    Ok(())
}

impl Discon {
    /// Loads `library` and prepares the calls with the controller input file `input`
    /// and the output root name `outname` (where the library may write its own logs,
    /// e.g. ROSCO's `<outname>.RO.dbg`). Nothing is called yet.
    pub fn load(
        library: &Path,
        input: &Path,
        outname: &Path,
        parameters: DisconParameters,
    ) -> Result<Discon, DisconError> {
        if !library.is_file() {
            return Err(DisconError::MissingLibrary(library.into()));
        }
        if !input.is_file() {
            return Err(DisconError::MissingInput(input.into()));
        }
        check_referenced_files(input)?;
        let infile = c_path(input)?;
        let out = c_path(outname)?;
        let out = out.as_bytes_with_nul();
        if out.len() > OUTNAME_LEN {
            return Err(DisconError::BadPath(outname.into()));
        }
        let mut outname_buf = vec![0u8; OUTNAME_LEN];
        outname_buf[..out.len()].copy_from_slice(out);
        // A library's initialisers run on load: that is what loading a controller means.
        #[allow(unsafe_code)]
        let lib =
            unsafe { libloading::Library::new(library) }.map_err(|source| DisconError::Load {
                path: library.into(),
                source,
            })?;
        // The symbol is taken with the Bladed signature; it stays valid while `lib` lives,
        // which the struct guarantees by holding both.
        #[allow(unsafe_code)]
        let func: DisconFn = unsafe {
            *lib.get::<DisconFn>(b"DISCON\0")
                .map_err(|source| DisconError::Symbol {
                    path: library.into(),
                    source,
                })?
        };
        Ok(Discon {
            path: library.into(),
            _library: lib,
            func,
            swap: vec![0.0; SWAP_LEN],
            infile,
            outname: outname_buf,
            message: vec![0u8; MESSAGE_LEN],
            parameters,
            started: false,
            finished: false,
            last_pitch_command: [parameters.fine_pitch_rad; 3],
            warnings: Vec::new(),
        })
    }

    /// The library's path.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Sets the demanded pitch reported in record 11 before the first call (ServoDyn
    /// starts it at the initial pitch) [rad].
    pub fn set_initial_pitch(&mut self, pitch_rad: f64) {
        self.last_pitch_command = [pitch_rad; 3];
    }

    fn fill(&mut self, status: f32, u: &DisconInputs) {
        let p = &self.parameters;
        let s = &mut self.swap;
        let mut set = |record: usize, v: f64| s[record - 1] = v as f32;
        set(1, status as f64);
        set(2, u.time_s);
        set(3, p.dt_s);
        set(4, u.pitch_rad[0]);
        set(5, p.fine_pitch_rad);
        set(6, p.min_pitch_rad);
        set(7, p.max_pitch_rad);
        set(8, -p.max_pitch_rate_rad_s);
        set(9, p.max_pitch_rate_rad_s);
        set(10, 0.0);
        set(11, self.last_pitch_command[0]);
        set(12, 0.0);
        set(13, p.rated_power_w);
        set(14, u.shaft_power_w);
        set(15, u.electrical_power_w);
        set(16, p.optimal_gain_n_m_s2);
        set(17, 0.0);
        set(18, p.rated_generator_speed_rad_s);
        set(19, p.rated_generator_speed_rad_s);
        set(20, u.generator_speed_rad_s);
        set(21, u.rotor_speed_rad_s);
        set(22, p.rated_generator_torque_n_m);
        set(23, u.generator_torque_n_m);
        set(24, 0.0);
        set(25, 0.0);
        set(26, 0.0);
        set(27, u.hub_wind_m_s);
        set(28, 0.0);
        set(29, 0.0);
        for b in 0..3 {
            set(30 + b, u.root_oop_moment_n_m[b]);
            set(69 + b, u.root_ip_moment_n_m[b]);
        }
        set(33, u.pitch_rad[1]);
        set(34, u.pitch_rad[2]);
        if status == 0.0 {
            set(35, 1.0);
        }
        set(37, 0.0);
        set(49, MESSAGE_LEN as f64);
        set(50, (self.infile.as_bytes().len() + 1) as f64);
        let outname_len = self.outname.iter().position(|&c| c == 0).unwrap_or(0);
        set(51, (outname_len + 1) as f64);
        set(53, u.tower_top_fa_acc_m_s2);
        set(54, 0.0);
        set(60, u.azimuth_rad);
        set(61, p.blades as f64);
        set(62, LOGGING_CHANNELS as f64);
        set(63, LOGGING_START as f64);
        set(64, OUTNAME_LEN as f64);
        set(66, 1001.0);
        set(95, p.air_density_kg_m3);
        set(98, 0.0);
        set(109, u.shaft_torque_n_m);
        set(110, u.thrust_n);
        set(117, 0.0);
        set(129, SWAP_LEN as f64);
    }

    fn call(&mut self, status: f32, u: &DisconInputs) -> Result<DisconOutputs, DisconError> {
        if self.finished {
            return Err(DisconError::Finished(self.path.clone()));
        }
        self.fill(status, u);
        self.message.fill(0);
        let mut fail: c_int = 0;
        // The buffers have the sizes announced in records 49, 50, 51, 64 and 129 and
        // outlive the call; the function pointer comes from the library held by `self`.
        #[allow(unsafe_code)]
        unsafe {
            (self.func)(
                self.swap.as_mut_ptr(),
                &mut fail,
                self.infile.as_ptr(),
                self.outname.as_ptr().cast(),
                self.message.as_mut_ptr().cast(),
            );
        }
        if fail != 0 {
            let end = self
                .message
                .iter()
                .position(|&c| c == 0)
                .unwrap_or(self.message.len());
            let message = String::from_utf8_lossy(&self.message[..end])
                .trim()
                .to_string();
            if fail < 0 {
                self.finished = true;
                return Err(DisconError::Failed {
                    path: self.path.clone(),
                    time_s: u.time_s,
                    code: fail,
                    message,
                });
            }
            if !message.is_empty() {
                self.warnings
                    .push(format!("t = {:.3} s: {message}", u.time_s));
            }
        }
        let r = |record: usize| self.swap[record - 1];
        let collective = r(45);
        let mut out = DisconOutputs {
            pitch_rad: [r(42) as f64, r(43) as f64, r(44) as f64],
            generator_torque_n_m: r(47) as f64,
            contactor: r(35) as f64,
        };
        // A library that sets only the collective demand (record 45) and leaves the
        // individual ones at zero is read as collective (ServoDyn's Ptch_Cntrl = 0).
        if out.pitch_rad.iter().all(|&x| x == 0.0) {
            out.pitch_rad = [collective as f64; 3];
        }
        for (what, v) in [
            ("pitch demand (record 42)", r(42)),
            ("pitch demand (record 43)", r(43)),
            ("pitch demand (record 44)", r(44)),
            ("collective pitch demand (record 45)", collective),
            ("generator torque demand (record 47)", r(47)),
        ] {
            if !v.is_finite() {
                return Err(DisconError::NonFinite {
                    path: self.path.clone(),
                    what,
                    value: v,
                    time_s: u.time_s,
                });
            }
        }
        self.last_pitch_command = out.pitch_rad;
        Ok(out)
    }

    /// One controller step: the first call initialises the library (status 0), later
    /// ones run it (status 1).
    pub fn step(&mut self, u: &DisconInputs) -> Result<DisconOutputs, DisconError> {
        let status = if self.started { 1.0 } else { 0.0 };
        self.started = true;
        self.call(status, u)
    }

    /// The final call (status −1); later calls are refused. Does nothing if the library
    /// was never called or has already finished.
    pub fn finish(&mut self, u: &DisconInputs) -> Result<(), DisconError> {
        if !self.started || self.finished {
            return Ok(());
        }
        let r = self.call(-1.0, u).map(|_| ());
        self.finished = true;
        r
    }
}

impl TurbineControl for Discon {
    fn update(&mut self, m: &Measurements) -> Result<Commands, SimError> {
        let out = self.step(&DisconInputs::from(m))?;
        Ok(Commands {
            pitch_rad: out.pitch_rad,
            generator_torque_n_m: out.generator_torque_n_m,
        })
    }

    fn finish(&mut self, m: &Measurements) -> Result<(), SimError> {
        Ok(Discon::finish(self, &DisconInputs::from(m))?)
    }
}

impl Drop for Discon {
    fn drop(&mut self) {
        // ServoDyn always makes the final call; a library may close its files there.
        let _ = self.finish(&DisconInputs::default());
    }
}
