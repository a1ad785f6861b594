//! Messages to the importer through its `fmi2CallbackLogger` or, for an
//! instance made by fmi3InstantiateCoSimulation, its `fmi3LogMessageCallback`
//! ([`Callback`]: everything else logs the same way whichever it is).
//!
//! The FMI 2 callback is variadic and printf-like: it is always called with the
//! format `"%s"` and the message as its one argument, so a `%` in a message
//! is never interpreted. The callback struct is copied at instantiation.
//! The FMI 3 callback takes the message as it is and no instance name.
//!
//! Which messages go out (FMI 2.0.4 §2.1.5): the message that comes with an
//! fmi2Error return (category `logStatusError`) always goes out, as the
//! standard says the logger "was called" whenever fmi2Error is returned, and so does a
//! warning (`logStatusWarning`, status fmi2Warning: a stop time before the move's end), which
//! the user needs whether or not they debug.
//! The debug categories (`logEvents`, `logStatusDiscard`, `logScript`: what a
//! maneuver script prints, which never goes to the process's own streams) go out only when
//! debug logging is on (`loggingOn` at fmi2Instantiate, or fmi2SetDebugLogging)
//! and the category is enabled.

use super::c_types::{
    fmi2CallbackFunctions, fmi2CallbackLogger, fmi2ComponentEnvironment, fmi2Discard, fmi2Error, fmi2OK,
    fmi2Status, fmi2Warning, fmi3LogMessageCallback,
};
use super::error::FmuError;
use super::state_machine::Version;
use std::ffi::{CStr, CString};

/// Longest message sent to the importer \[bytes\]: a message quotes what the caller passed
/// (a string parameter, a script's error), and the importer's log should not grow by
/// megabytes because of it. Longer messages are cut with a note of their length.
pub const MAX_MESSAGE_BYTES: usize = 4096;

/// Longest instance name passed to the logger \[bytes\] (the name is the importer's choice).
pub const MAX_NAME_BYTES: usize = 256;

/// `s` cut to at most `max` bytes (on a character boundary), with a note of its length when cut.
pub fn abbreviate(s: &str, max: usize) -> std::borrow::Cow<'_, str> {
    if s.len() <= max {
        return s.into();
    }
    let note = format!("… [cut: {} bytes in all]", s.len());
    let mut end = max.saturating_sub(note.len());
    while !s.is_char_boundary(end) {
        end -= 1;
    }
    format!("{}{note}", &s[..end]).into()
}

/// A log category declared in the modelDescription.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Category {
    /// State changes and what initialization designed.
    Events,
    /// Why status information returned fmi2Discard.
    StatusDiscard,
    /// Why a call returned fmi2Error.
    StatusError,
    /// What a maneuver script printed (`print`, `debug`).
    Script,
    /// A run that will not show what the user asked for (a stop time before the move's end).
    StatusWarning,
}

impl Category {
    /// Every category, in the order of `<LogCategories>`.
    pub const ALL: [Category; 5] = [
        Category::Events,
        Category::StatusDiscard,
        Category::StatusError,
        Category::Script,
        Category::StatusWarning,
    ];

    /// The name in the modelDescription.
    pub fn name(self) -> &'static str {
        match self {
            Category::Events => "logEvents",
            Category::StatusDiscard => "logStatusDiscard",
            Category::StatusError => "logStatusError",
            Category::Script => "logScript",
            Category::StatusWarning => "logStatusWarning",
        }
    }

    fn c_name(self) -> &'static CStr {
        match self {
            Category::Events => c"logEvents",
            Category::StatusDiscard => c"logStatusDiscard",
            Category::StatusError => c"logStatusError",
            Category::Script => c"logScript",
            Category::StatusWarning => c"logStatusWarning",
        }
    }

    /// The description in the modelDescription.
    pub fn description(self) -> &'static str {
        match self {
            Category::Events => {
                "state changes, the designed command (T, dtau, steps), settings that are ignored"
            }
            Category::StatusDiscard => "why a status query returned fmi2Discard or fmi3Discard",
            Category::StatusError => {
                "why a call returned fmi2Error or fmi3Error (always sent, whatever the debug logging settings)"
            }
            Category::Script => "what the maneuver script printed (print, debug)",
            Category::StatusWarning => {
                "a run that will not show what was asked for, e.g. a stop time before the move ends \
                 (always sent, whatever the debug logging settings)"
            }
        }
    }

    fn status(self) -> fmi2Status {
        match self {
            Category::Events => fmi2OK,
            Category::StatusDiscard => fmi2Discard,
            Category::StatusError => fmi2Error,
            Category::Script => fmi2OK,
            Category::StatusWarning => fmi2Warning,
        }
    }

    fn bit(self) -> u8 {
        1 << self as u8
    }

    /// The category called `name`, if declared.
    pub fn from_name(name: &str) -> Option<Category> {
        Category::ALL.into_iter().find(|c| c.name() == name)
    }
}

/// The importer's logging callback, of the FMI version the instance was made by.
#[derive(Clone, Copy, Debug)]
pub enum Callback {
    /// FMI 2.0's `fmi2CallbackLogger` (variadic, with the instance name).
    Fmi2(fmi2CallbackLogger),
    /// FMI 3.0's `fmi3LogMessageCallback` (the message as it is, no instance name).
    Fmi3(fmi3LogMessageCallback),
}

impl Callback {
    fn is_some(self) -> bool {
        match self {
            Callback::Fmi2(cb) => cb.is_some(),
            Callback::Fmi3(cb) => cb.is_some(),
        }
    }
}

/// The importer's logger and the debug logging settings of one instance.
#[derive(Debug)]
pub struct Logger {
    callback: Callback,
    environment: fmi2ComponentEnvironment,
    instance_name: CString,
    /// Debug logging on (`loggingOn`)?
    debug: bool,
    /// Enabled debug categories (bit per [`Category`]).
    enabled: u8,
}

const ALL_BITS: u8 = (1 << Category::ALL.len()) - 1;

impl Logger {
    /// A logger over the importer's callbacks (copied), `None` for no logging at all.
    pub fn new(functions: Option<&fmi2CallbackFunctions>, instance_name: &str, logging_on: bool) -> Self {
        Logger {
            callback: Callback::Fmi2(functions.and_then(|f| f.logger)),
            environment: functions.map_or(std::ptr::null_mut(), |f| f.componentEnvironment),
            instance_name: c_string(&abbreviate(instance_name, MAX_NAME_BYTES)),
            debug: logging_on,
            enabled: ALL_BITS,
        }
    }

    /// A logger over an FMI 3 importer's `logMessage` (NULL: no logging at all) and its
    /// instance environment.
    pub fn new_fmi3(
        log_message: fmi3LogMessageCallback,
        environment: fmi2ComponentEnvironment,
        instance_name: &str,
        logging_on: bool,
    ) -> Self {
        Logger {
            callback: Callback::Fmi3(log_message),
            environment,
            instance_name: c_string(&abbreviate(instance_name, MAX_NAME_BYTES)),
            debug: logging_on,
            enabled: ALL_BITS,
        }
    }

    /// The FMI version of the callback, which is the version the instance was created through.
    pub fn version(&self) -> Version {
        match self.callback {
            Callback::Fmi2(_) => Version::Fmi2,
            Callback::Fmi3(_) => Version::Fmi3,
        }
    }

    /// fmi2SetDebugLogging: with no categories, `on` switches debug logging as a whole;
    /// with categories, it switches those (and turns debug logging on if any is enabled).
    pub fn set_debug_logging(&mut self, on: bool, categories: &[&str]) -> Result<(), FmuError> {
        if categories.is_empty() {
            self.debug = on;
            self.enabled = ALL_BITS;
            return Ok(());
        }
        let mut bits = 0;
        for name in categories {
            let c = Category::from_name(name).ok_or_else(|| {
                FmuError::Category(name.to_string(), Category::ALL.map(Category::name).join(", "))
            })?;
            bits |= c.bit();
        }
        if on {
            if !self.debug {
                self.enabled = 0;
            }
            self.enabled |= bits;
            self.debug = true;
        } else {
            self.enabled &= !bits;
        }
        Ok(())
    }

    /// Whether a message of `category` would go out (so that callers can skip formatting).
    pub fn enabled(&self, category: Category) -> bool {
        self.callback.is_some()
            && (matches!(category, Category::StatusError | Category::StatusWarning)
                || (self.debug && self.enabled & category.bit() != 0))
    }

    /// Sends `message` in `category`, if that category goes out.
    pub fn log(&self, category: Category, message: &str) {
        if !self.enabled(category) {
            return;
        }
        // the unit's own messages show computed numbers to meaningful digits; what a script
        // printed goes out as it printed it
        let message = match category {
            Category::Script => std::borrow::Cow::Borrowed(message),
            _ => crate::digits::round_long_numbers(message),
        };
        let msg = c_string(&abbreviate(&message, MAX_MESSAGE_BYTES));
        match self.callback {
            // SAFETY: the importer gave this callback for this purpose; every pointer passed is a
            // valid NUL-terminated string that outlives the call, and "%s" consumes exactly one.
            Callback::Fmi2(Some(cb)) => unsafe {
                cb(
                    self.environment,
                    self.instance_name.as_ptr(),
                    category.status(),
                    category.c_name().as_ptr(),
                    c"%s".as_ptr(),
                    msg.as_ptr(),
                )
            },
            // SAFETY: as above; the FMI 3 callback takes the message itself (fmi3Status has
            // fmi2Status's numbers for every status sent here).
            Callback::Fmi3(Some(cb)) => unsafe {
                cb(self.environment, category.status(), category.c_name().as_ptr(), msg.as_ptr())
            },
            Callback::Fmi2(None) | Callback::Fmi3(None) => {}
        }
    }

    /// Sends a `logEvents` message built only when it goes out.
    pub fn event(&self, message: impl FnOnce() -> String) {
        if self.enabled(Category::Events) {
            self.log(Category::Events, &message());
        }
    }
}

fn c_string(s: &str) -> CString {
    CString::new(s.replace('\0', " ")).unwrap_or_default()
}
