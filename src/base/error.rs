//! The error of a value given under a name: a flag, a config key, a column.

/// A parameter value that cannot be used. `key` is the parameter's name as the user wrote it (a config
/// key such as `alpha`, a column, a file and a key in it), or, where `option` is set, the name of an
/// option of the call (such as `x` of a figure's options): a command line spells that as its flag
/// (`--x`) with [`ConfigError::options_as_flags`]. `message` says what would be right.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{key}: {message}")]
pub struct ConfigError {
    /// What holds the value: a key, a column, a file and a key in it, or an option's name.
    pub key: String,
    /// What is wrong with the value and what would be right.
    pub message: String,
    /// Whether `key` is the name of an option of the call.
    pub option: bool,
}

impl ConfigError {
    /// The error of the value under `key`, with `message` saying what would be right.
    pub fn new(key: impl Into<String>, message: impl Into<String>) -> Self {
        ConfigError {
            key: key.into(),
            message: message.into(),
            option: false,
        }
    }

    /// The error of the value given to the option `name` of a call, named as a command line names its
    /// flag without the dashes (`log_x` for `--log-x`), with `message` saying what would be right.
    pub fn option(name: &str, message: impl Into<String>) -> Self {
        ConfigError {
            key: name.to_string(),
            message: message.into(),
            option: true,
        }
    }

    /// The same error, its key spelled as the flag of a command line if it names an option (see
    /// [`ConfigError::option`]), else as it is.
    pub fn options_as_flags(self) -> ConfigError {
        if self.option { self.as_flag() } else { self }
    }

    /// The same error named by the flag the user typed: `call_cost` becomes `--call-cost`.
    pub fn as_flag(self) -> ConfigError {
        ConfigError {
            key: format!("--{}", self.key.replace('_', "-")),
            message: self.message,
            option: false,
        }
    }
}
