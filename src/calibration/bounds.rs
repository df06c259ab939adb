//! Plausibility bounds on the calibration's physical fields: a value outside them is
//! refused with the bound in the message, so a calibration that would make the FMU
//! compute nonsense (a rotor radius of 1e308 m, a sample time of 1e308 s) never loads.
//!
//! The bounds are wide: they hold every turbine from a 1 kW research rotor to beyond
//! today's largest (IEA 22 MW, R = 142 m), and are there to catch corrupt or mistyped
//! files, not to judge a design.

/// A closed interval a field must lie in.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bound {
    /// Smallest plausible value.
    pub min: f64,
    /// Largest plausible value.
    pub max: f64,
    /// Unit of the bounds.
    pub unit: &'static str,
    /// Why these bounds.
    pub why: &'static str,
}

impl Bound {
    /// True if `v` is finite and inside the bound.
    pub fn holds(&self, v: f64) -> bool {
        v.is_finite() && v >= self.min && v <= self.max
    }
}

/// Rotor radius R.
pub const ROTOR_RADIUS_M: Bound = Bound {
    min: 0.5,
    max: 300.0,
    unit: "m",
    why: "a wind turbine rotor",
};

/// Sample time Ts of the tower model.
pub const SAMPLE_TIME_S: Bound = Bound {
    min: 1e-5,
    max: 1.0,
    unit: "s",
    why: "a tower model must resolve its first fore-aft mode, 0.1-1 Hz",
};

/// Scale of the thrust input.
pub const INPUT_SCALE_N: Bound = Bound {
    min: 1e-3,
    max: 1e9,
    unit: "N",
    why: "a rotor thrust scale",
};

/// Offset of the thrust input.
pub const INPUT_OFFSET_N: Bound = Bound {
    min: -1e9,
    max: 1e9,
    unit: "N",
    why: "a rotor thrust",
};

/// Scale of a model output (deflection, acceleration, moment in their SI units).
pub const OUTPUT_SCALE: Bound = Bound {
    min: 1e-12,
    max: 1e12,
    unit: "(output unit)",
    why: "a measured tower signal",
};

/// Offset of a model output.
pub const OUTPUT_OFFSET: Bound = Bound {
    min: -1e12,
    max: 1e12,
    unit: "(output unit)",
    why: "a measured tower signal",
};

/// Minimum rotor speed.
pub const MIN_ROTOR_SPEED_RAD_S: Bound = Bound {
    min: 0.0,
    max: 20.0,
    unit: "rad/s",
    why: "0 to 190 rpm",
};

/// Initial thrust and its standard deviation.
pub const THRUST_N: Bound = Bound {
    min: -1e9,
    max: 1e9,
    unit: "N",
    why: "a rotor thrust",
};

/// Thrust random-walk intensity.
pub const THRUST_PROCESS_NOISE_N2_PER_S: Bound = Bound {
    min: 0.0,
    max: 1e18,
    unit: "N²/s",
    why: "thrust changes of up to 1e9 N per second",
};

/// Standard deviation of the deflection sensor noise.
pub const DEFLECTION_NOISE_STD_M: Bound = Bound {
    min: 0.0,
    max: 10.0,
    unit: "m",
    why: "a tower-top deflection sensor",
};

/// Time constant of the fused filter's wind process.
pub const WIND_TIME_CONSTANT_S: Bound = Bound {
    min: 0.01,
    max: 1e4,
    unit: "s",
    why: "a turbulence time scale (absent for a random walk)",
};

/// Drivetrain inertia on the low-speed shaft (rotor plus G² times the generator).
pub const DRIVETRAIN_INERTIA_KG_M2: Bound = Bound {
    min: 1.0,
    max: 1e10,
    unit: "kg·m²",
    why: "a 1 kW rotor to beyond a 22 MW one (about 2e8 kg·m²)",
};

/// Gearbox ratio, generator speed over rotor speed.
pub const GEARBOX_RATIO: Bound = Bound {
    min: 1.0,
    max: 1000.0,
    unit: "1",
    why: "direct drive (1) to a three-stage gearbox (about 100-150)",
};

/// Wind random-walk intensity of the fused filter.
pub const WIND_PROCESS_NOISE_M2_PER_S3: Bound = Bound {
    min: 1e-6,
    max: 1e4,
    unit: "m²/s³",
    why: "wind changes of up to 100 m/s within a second",
};

/// Rotor-speed process noise intensity of the fused filter.
pub const ROTOR_SPEED_PROCESS_NOISE_RAD2_PER_S3: Bound = Bound {
    min: 0.0,
    max: 100.0,
    unit: "rad²/s³",
    why: "rotor accelerations of up to 10 rad/s²",
};

/// Rotor-speed measurement noise standard deviation.
pub const ROTOR_SPEED_NOISE_STD_RAD_S: Bound = Bound {
    min: 1e-9,
    max: 1.0,
    unit: "rad/s",
    why: "a rotor speed sensor (an encoder, about 1e-3 rad/s)",
};

/// Wind the fused filter starts from.
pub const INITIAL_WIND_M_S: Bound = Bound {
    min: 0.1,
    max: 50.0,
    unit: "m/s",
    why: "a wind a turbine operates or survives in",
};

/// Standard deviation of the starting wind.
pub const INITIAL_WIND_STD_M_S: Bound = Bound {
    min: 1e-3,
    max: 50.0,
    unit: "m/s",
    why: "an uncertainty within the range of winds",
};
