//! The run parameters by name: how each is read from a config value and shown in a CSV column.
//!
//! A sweep config key, a CSV parameter column and a `rgoal run` flag are the same name (the flag with
//! dashes). Adding a parameter to [`crate::run::RunConfig`] means adding one line to [`PARAMS`].

use crate::run::RunConfig;

/// A parameter value as a config file gives it.
#[derive(Clone, Debug, PartialEq)]
pub enum Value {
    Int(i64),
    Float(f64),
    Str(String),
    Bool(bool),
}

impl Value {
    /// Converts a TOML value; arrays and tables are not parameter values.
    pub fn from_toml(v: &toml::Value) -> Option<Value> {
        match v {
            toml::Value::Integer(i) => Some(Value::Int(*i)),
            toml::Value::Float(f) => Some(Value::Float(*f)),
            toml::Value::String(s) => Some(Value::Str(s.clone())),
            toml::Value::Boolean(b) => Some(Value::Bool(*b)),
            _ => None,
        }
    }

    pub fn to_toml(&self) -> toml::Value {
        match self {
            Value::Int(i) => toml::Value::Integer(*i),
            Value::Float(f) => toml::Value::Float(*f),
            Value::Str(s) => toml::Value::String(s.clone()),
            Value::Bool(b) => toml::Value::Boolean(*b),
        }
    }

    fn describe(&self) -> String {
        match self {
            Value::Int(i) => format!("the integer {i}"),
            Value::Float(f) => format!("the number {f}"),
            Value::Str(s) => format!("the string {s:?}"),
            Value::Bool(b) => format!("the boolean {b}"),
        }
    }
}

/// One run parameter.
pub struct Param {
    pub name: &'static str,
    /// Sets the parameter from a config value; the error says what was expected.
    pub set: fn(&mut RunConfig, &Value) -> Result<(), String>,
    /// The parameter's value as written in CSV columns and manifests.
    pub show: fn(&RunConfig) -> String,
    /// The parameter's value as a TOML value, for manifests.
    pub get: fn(&RunConfig) -> Value,
}

fn as_unsigned(v: &Value, max: u64) -> Result<u64, String> {
    match v {
        Value::Int(i) if *i >= 0 && (*i as u64) <= max => Ok(*i as u64),
        Value::Int(i) if *i < 0 => Err(format!("expected a non-negative integer, got {i}")),
        Value::Int(i) => Err(format!("expected an integer of at most {max}, got {i}")),
        other => Err(format!("expected a non-negative integer, got {}", other.describe())),
    }
}

fn as_float(v: &Value) -> Result<f64, String> {
    match v {
        Value::Int(i) => Ok(*i as f64),
        Value::Float(f) => Ok(*f),
        other => Err(format!("expected a number, got {}", other.describe())),
    }
}

macro_rules! param {
    ($name:ident, u64) => {
        Param {
            name: stringify!($name),
            set: |c, v| {
                c.$name = as_unsigned(v, i64::MAX as u64)?;
                Ok(())
            },
            show: |c| c.$name.to_string(),
            get: |c| Value::Int(c.$name as i64),
        }
    };
    ($name:ident, u32) => {
        Param {
            name: stringify!($name),
            set: |c, v| {
                c.$name = as_unsigned(v, u64::from(u32::MAX))? as u32;
                Ok(())
            },
            show: |c| c.$name.to_string(),
            get: |c| Value::Int(i64::from(c.$name)),
        }
    };
    ($name:ident, f32) => {
        Param {
            name: stringify!($name),
            set: |c, v| {
                c.$name = as_float(v)? as f32;
                Ok(())
            },
            show: |c| c.$name.to_string(),
            // Through the shortest decimal form, so that 0.1f32 is 0.1 and not 0.10000000149011612.
            get: |c| Value::Float(c.$name.to_string().parse().expect("an f32 prints as a number")),
        }
    };
    ($name:ident, f64) => {
        Param {
            name: stringify!($name),
            set: |c, v| {
                c.$name = as_float(v)?;
                Ok(())
            },
            show: |c| c.$name.to_string(),
            get: |c| Value::Float(c.$name),
        }
    };
}

macro_rules! choice_param {
    ($name:ident, bool) => {
        Param {
            name: stringify!($name),
            set: |c, v| {
                c.$name = match v {
                    Value::Bool(b) => *b,
                    other => return Err(format!("expected true or false, got {}", other.describe())),
                };
                Ok(())
            },
            show: |c| c.$name.to_string(),
            get: |c| Value::Bool(c.$name),
        }
    };
    ($name:ident, $ty:ty) => {
        Param {
            name: stringify!($name),
            set: |c, v| {
                c.$name = match v {
                    Value::Str(s) => s.parse::<$ty>()?,
                    other => {
                        return Err(format!(
                            "expected one of {}, got {}",
                            <$ty>::CHOICES
                                .iter()
                                .map(|c| format!("{c:?}"))
                                .collect::<Vec<_>>()
                                .join(", "),
                            other.describe()
                        ));
                    }
                };
                Ok(())
            },
            show: |c| c.$name.to_string(),
            get: |c| Value::Str(c.$name.to_string()),
        }
    };
}

/// Every run parameter, in the order of the CSV columns and of the grid's axes (the last varies fastest).
pub const PARAMS: &[Param] = &[
    param!(steps, u64),
    param!(bin, u64),
    param!(depth, u32),
    param!(think, u32),
    param!(pretrain, u64),
    param!(alpha, f32),
    param!(beta, f32),
    param!(call_cost, f32),
    param!(init_value, f32),
    param!(init_noise, f32),
    param!(near_distance, f64),
    param!(max_episode_steps, u64),
    param!(max_episode_virtual, u64),
    choice_param!(stack, bool),
    choice_param!(policy, crate::variant::Policy),
    param!(epsilon, f32),
    choice_param!(target, crate::variant::Target),
    choice_param!(value, crate::variant::Value),
    choice_param!(start, crate::variant::Start),
    choice_param!(beta_schedule, crate::variant::BetaSchedule),
    param!(beta_end, f32),
];

/// The parameter called `name`.
pub fn find(name: &str) -> Option<&'static Param> {
    PARAMS.iter().find(|p| p.name == name)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_field_round_trips_through_its_param() {
        let defaults = RunConfig::default();
        for p in PARAMS {
            let mut c = RunConfig::default();
            (p.set)(&mut c, &(p.get)(&defaults)).unwrap();
            assert_eq!(c, defaults, "{}", p.name);
        }
        // Every field of RunConfig is a param: the serde field list and PARAMS agree.
        let serde_keys: Vec<String> = match toml::Value::try_from(&defaults).unwrap() {
            toml::Value::Table(t) => t.keys().cloned().collect(),
            _ => unreachable!(),
        };
        let mut names: Vec<String> = PARAMS.iter().map(|p| p.name.to_string()).collect();
        names.sort();
        let mut serde_keys = serde_keys;
        serde_keys.sort();
        assert_eq!(names, serde_keys);
    }

    #[test]
    fn type_errors_say_what_was_expected() {
        let mut c = RunConfig::default();
        assert_eq!(
            (find("depth").unwrap().set)(&mut c, &Value::Float(1.5)),
            Err("expected a non-negative integer, got the number 1.5".into())
        );
        assert!(
            (find("steps").unwrap().set)(&mut c, &Value::Int(-3))
                .unwrap_err()
                .contains("non-negative")
        );
        assert!(
            (find("alpha").unwrap().set)(&mut c, &Value::Str("x".into()))
                .unwrap_err()
                .contains("a number")
        );
        (find("beta").unwrap().set)(&mut c, &Value::Int(2)).unwrap();
        assert_eq!(c.beta, 2.0);
    }
}
