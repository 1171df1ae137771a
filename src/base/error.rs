//! The error of a value given under a name: a flag, a config key, a column.

/// A parameter value that cannot be used. `key` is the parameter's name as the user wrote it (a flag
/// such as `--alpha` or a config key such as `alpha`), and `message` says what would be right.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{key}: {message}")]
pub struct ConfigError {
    pub key: String,
    pub message: String,
}

impl ConfigError {
    /// The error of the value under `key`, with `message` saying what would be right.
    pub fn new(key: impl Into<String>, message: impl Into<String>) -> Self {
        ConfigError {
            key: key.into(),
            message: message.into(),
        }
    }

    /// The same error named by the flag the user typed: `call_cost` becomes `--call-cost`.
    pub fn as_flag(self) -> ConfigError {
        ConfigError {
            key: format!("--{}", self.key.replace('_', "-")),
            message: self.message,
        }
    }
}
