//! The instance machinery every model of this library shares, written once: the
//! status, the logger and its categories, error and fatal escalation, the state
//! machine's allowed-call checks, `fmi*SetDebugLogging`, the start time of
//! `fmi2SetupExperiment` (or `fmi3EnterInitializationMode`), the checks of a
//! communication step, `fmi*Terminate` and the last successful time.
//!
//! A model's instance (the estimator's [`super::instance::Instance`], the plant's
//! `super::plant::instance::PlantInstance`) holds one [`Core`] and adds only what is
//! its own: what its variables read and write, what a step computes, what a saved
//! state holds.

use super::api::Api;
use super::fsm::{self, State};
use super::variables::{slot, Accessors, Kind, Repr, Value, TIME_VR};

/// FMI status, in escalating order.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Status {
    /// All well.
    Ok,
    /// Something to note; results usable.
    Warning,
    /// The call's result should be discarded; the instance is intact.
    Discard,
    /// The call failed; the instance is in the error state.
    Error,
    /// The instance is corrupt.
    Fatal,
}

/// Where log messages go: the master's logger callback, behind the C ABI.
pub trait Logger {
    /// Pass one message on.
    fn log(&self, status: Status, category: &str, message: &str);
}

/// The part of an instance that does not depend on the model.
pub struct Core {
    api: &'static Api,
    logger: Box<dyn Logger>,
    logging_on: bool,
    /// The model's log categories (of its model description).
    known: &'static [&'static str],
    /// Bit i set: category `known[i]` enabled.
    categories: u32,
    /// The state machine's state.
    pub state: State,
    /// The current simulation time [s].
    pub time: f64,
}

impl Core {
    /// A core in state [`State::Instantiated`] at time 0 s, logging the categories
    /// `known` of its model.
    pub fn new(
        api: &'static Api,
        logger: Box<dyn Logger>,
        logging_on: bool,
        known: &'static [&'static str],
    ) -> Core {
        Core {
            api,
            logger,
            logging_on,
            known,
            categories: u32::MAX,
            state: State::Instantiated,
            time: 0.0,
        }
    }

    /// The FMI version served.
    #[inline]
    pub fn api(&self) -> &'static Api {
        self.api
    }

    /// Whether a message of `status` in `category` reaches the logger (errors always do):
    /// a message that would not is not worth formatting.
    pub fn enabled(&self, status: Status, category: &str) -> bool {
        let bit = |name: &str| {
            self.known
                .iter()
                .position(|c| *c == name)
                .is_some_and(|i| self.categories & (1 << i) != 0)
        };
        status >= Status::Error || (self.logging_on && (bit("logAll") || bit(category)))
    }

    /// Log a message if its category is enabled (errors always are).
    pub fn log(&self, status: Status, category: &str, message: &str) {
        if self.enabled(status, category) {
            self.logger.log(status, category, message);
        }
    }

    /// Log an error, enter the error state, return [`Status::Error`].
    pub fn error(&mut self, function: &str, message: &str) -> Status {
        self.log(
            Status::Error,
            "logStatusError",
            &format!("{function}: {message}"),
        );
        if self.state != State::Fatal {
            self.state = State::Error;
        }
        Status::Error
    }

    /// Log a fatal error, enter the fatal state, return [`Status::Fatal`].
    pub fn fatal(&mut self, function: &str, message: &str) -> Status {
        self.log(
            Status::Fatal,
            "logStatusFatal",
            &format!("{function}: {message}"),
        );
        self.state = State::Fatal;
        Status::Fatal
    }

    /// Check that `function` may be called now (its state mask is `mask`).
    #[inline]
    pub fn allowed(&mut self, function: &str, mask: u32) -> bool {
        if self.state.is_in(mask) {
            return true;
        }
        self.not_allowed(function);
        false
    }

    /// Log the illegal call sequence and enter the error state (the cold half of
    /// [`Core::allowed`]).
    #[cold]
    #[inline(never)]
    fn not_allowed(&mut self, function: &str) {
        let msg = format!(
            "illegal call sequence: not allowed in state {}",
            self.api.state_name(self.state)
        );
        self.error(function, &msg);
    }

    /// The loop of `fmi*Get<Type>` once the call is allowed: the values of `vrs` from the
    /// model's `view` through its generated table `A`, into the C type `C` (FMI 3.0's
    /// `time` at [`TIME_VR`] too); "no such variable" for the first value reference that
    /// is none. Allocates nothing unless it fails.
    #[inline]
    pub fn read<T: Value, C: Repr<T>, A: Accessors>(
        &mut self,
        f: &str,
        view: &A::View<'_>,
        vrs: &[u32],
        values: &mut [C],
    ) -> Status {
        for (&r, out) in vrs.iter().zip(values.iter_mut()) {
            match slot::<T, A>(r) {
                Some(s) => *out = C::to_c((s.get)(view)),
                None => match self.independent::<T>(r) {
                    Some(x) => *out = C::to_c(x),
                    None => return self.unknown_vr(f, T::KIND, r),
                },
            }
        }
        Status::Ok
    }

    /// Variable `vr` of type `T` if it is the independent variable `time` (FMI 3.0, value
    /// reference [`TIME_VR`]; FMI 2.0 has none).
    #[inline]
    fn independent<T: Value>(&self, vr: u32) -> Option<T> {
        if self.api.independent_time && vr == TIME_VR {
            T::independent(self.time)
        } else {
            None
        }
    }

    /// True if `vr` is the independent variable `time` of this FMI version (which
    /// cannot be set).
    #[inline]
    pub fn is_time(&self, vr: u32) -> bool {
        self.api.independent_time && vr == TIME_VR
    }

    /// Check that the FMU-state function `f` (get, set, serialise, deserialise) may be
    /// called now.
    #[inline]
    pub fn allowed_fmu_state(&mut self, f: &str) -> bool {
        self.allowed(f, fsm::FMU_STATE)
    }

    /// `fmi*SetFMUstate`'s last step, once the model's own part is restored: take the
    /// saved state-machine state and time [s], log it, return [`Status::Ok`].
    pub fn restored(&mut self, state: State, time: f64) -> Status {
        self.state = state;
        self.time = time;
        self.log(
            Status::Ok,
            "logEvents",
            &format!("restored the state at t = {time} s"),
        );
        Status::Ok
    }

    /// Log "no such variable" and enter the error state.
    #[cold]
    #[inline(never)]
    pub fn unknown_vr(&mut self, f: &str, kind: Kind, r: u32) -> Status {
        let t = self.api.type_name(kind);
        self.error(f, &format!("no {t} variable has value reference {r}"))
    }

    /// `fmi*SetDebugLogging`: the categories given (all if none) of the model's.
    pub fn set_debug_logging(&mut self, on: bool, categories: &[&str]) -> Status {
        let f = self.api.set_debug_logging;
        if !self.allowed(f, fsm::SET_DEBUG_LOGGING) {
            return Status::Error;
        }
        let mut mask = 0;
        for c in categories {
            match self.known.iter().position(|k| k == c) {
                Some(i) => mask |= 1 << i,
                None => {
                    let m = format!(
                        "unknown log category `{c}` (known: {})",
                        self.known.join(", ")
                    );
                    return self.error(f, &m);
                }
            }
        }
        self.logging_on = on;
        self.categories = if categories.is_empty() {
            u32::MAX
        } else {
            mask
        };
        Status::Ok
    }

    /// `fmi2SetupExperiment` (in FMI 3.0 part of `fmi3EnterInitializationMode`): check
    /// the start time and a stop time if one is given (after the start), and set the
    /// time to the start.
    pub fn setup_experiment(&mut self, start_time: f64, stop_time: Option<f64>) -> Status {
        let f = self.api.setup_experiment;
        if !self.allowed(f, fsm::SETUP_EXPERIMENT) {
            return Status::Error;
        }
        if !start_time.is_finite() {
            return self.error(f, &format!("startTime = {start_time} is not finite"));
        }
        if let Some(stop) = stop_time {
            if !(stop.is_finite() && stop >= start_time) {
                let m =
                    format!("stopTime = {stop} is not finite or before startTime = {start_time}");
                return self.error(f, &m);
            }
        }
        self.time = start_time;
        Status::Ok
    }

    /// `fmi*EnterInitializationMode` (after the start time).
    pub fn enter_initialization_mode(&mut self) -> Status {
        if !self.allowed(
            self.api.enter_initialization_mode,
            fsm::ENTER_INITIALIZATION_MODE,
        ) {
            return Status::Error;
        }
        self.state = State::InitializationMode;
        Status::Ok
    }

    /// `fmi*Terminate`.
    pub fn terminate(&mut self) -> Status {
        if !self.allowed(self.api.terminate, fsm::TERMINATE) {
            return Status::Error;
        }
        self.state = State::Terminated;
        Status::Ok
    }

    /// `fmi2GetRealStatus(fmi2LastSuccessfulTime)` (FMI 3.0: `fmi3DoStep`'s
    /// `lastSuccessfulTime`).
    pub fn last_successful_time(&mut self) -> Result<f64, Status> {
        if !self.allowed(self.api.last_successful_time, fsm::GET_STATUS) {
            return Err(Status::Error);
        }
        Ok(self.time)
    }

    /// The checks of `fmi*DoStep(t, h)` on a model of internal step `ts` [s]: allowed
    /// now, `h > 0`, `t` the current time, `h` an integer multiple `k` of `ts`. Returns
    /// `k`; `Err` after logging why not. `step_name` names `ts` in the message ("the
    /// model's sample time Ts"), `hint` is appended to it.
    #[inline]
    pub fn steps(
        &mut self,
        t: f64,
        h: f64,
        ts: f64,
        step_name: &str,
        hint: &str,
    ) -> Result<u64, Status> {
        let f = self.api.do_step;
        if !self.allowed(f, fsm::DO_STEP) {
            return Err(Status::Error);
        }
        if !(h.is_finite() && h > 0.0) {
            let m = format!("communicationStepSize h = {h} s: must be > 0");
            return Err(self.error(f, &m));
        }
        if !(t - self.time).abs().le(&(1e-9 * self.time.abs().max(1.0))) {
            let m = format!(
                "currentCommunicationPoint = {t} s is not the FMU's current time {} s",
                self.time
            );
            return Err(self.error(f, &m));
        }
        // The nearest integer to h / ts (a truncating cast: `round` is a libm call).
        let k = ((h / ts).min(1e15) + 0.5) as u64 as f64;
        if k < 1.0 || (h - k * ts).abs() > 1e-6 * ts {
            let m = format!(
                "communicationStepSize h = {h} s is not an integer multiple of {step_name} = {ts} s{hint}"
            );
            return Err(self.error(f, &m));
        }
        Ok(k as u64)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fmu::api::{FMI2, FMI3};
    use std::cell::RefCell;
    use std::rc::Rc;

    #[derive(Clone, Default)]
    struct Log(Rc<RefCell<Vec<String>>>);
    impl Logger for Log {
        fn log(&self, _: Status, category: &str, message: &str) {
            self.0.borrow_mut().push(format!("{category}: {message}"));
        }
    }

    const KNOWN: &[&str] = &["logEvents", "logStatusError", "logAll"];

    #[test]
    fn errors_escalate_and_only_enabled_categories_log() {
        let log = Log::default();
        let mut c = Core::new(&FMI3, Box::new(log.clone()), true, KNOWN);
        assert_eq!(c.set_debug_logging(true, &["logStatusError"]), Status::Ok);
        c.log(Status::Ok, "logEvents", "not logged");
        assert_eq!(c.terminate(), Status::Error);
        assert_eq!(c.state, State::Error);
        assert_eq!(
            log.0.borrow().as_slice(),
            ["logStatusError: fmi3Terminate: illegal call sequence: not allowed in state Instantiated"]
        );
        assert_eq!(c.fatal("f", "broken"), Status::Fatal);
        assert_eq!(c.error("f", "after"), Status::Error);
        assert_eq!(
            c.state,
            State::Fatal,
            "an error does not leave the fatal state"
        );
        let mut d = Core::new(&FMI2, Box::new(log.clone()), true, KNOWN);
        assert_eq!(d.set_debug_logging(true, &["logNothing"]), Status::Error);
        assert!(log.0.borrow().last().unwrap().contains("known: logEvents"));
    }

    #[test]
    fn step_checks_name_the_step() {
        let log = Log::default();
        let mut c = Core::new(&FMI2, Box::new(log.clone()), false, KNOWN);
        assert_eq!(c.setup_experiment(1.0, Some(0.5)), Status::Error);
        let mut c = Core::new(&FMI2, Box::new(log.clone()), false, KNOWN);
        assert_eq!(c.setup_experiment(1.0, Some(2.0)), Status::Ok);
        assert_eq!(c.enter_initialization_mode(), Status::Ok);
        c.state = State::StepComplete;
        assert_eq!(c.steps(1.0, 0.5, 0.1, "Ts", ""), Ok(5));
        assert_eq!(
            c.steps(1.0, 0.55, 0.1, "the step", " (hint)"),
            Err(Status::Error)
        );
        let last = log.0.borrow().last().unwrap().clone();
        assert!(
            last.ends_with("integer multiple of the step = 0.1 s (hint)"),
            "{last}"
        );
    }
}
