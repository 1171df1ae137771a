//! The machinery behind [`super::params`]: how a parameter's value is read from a config value or a
//! flag's text, shown in a CSV column, and hashed into a run's fingerprint, for each type a parameter can
//! have; and the [`Param`] entry that the declaration makes of each parameter.

use crate::agent::{BetaSchedule, Method, OptionPolicy, Policy, Start, Target, ValueTerm};
use crate::base::hash::Fnv1a;

use super::RunConfig;

/// A parameter value as a config file or a flag gives it.
#[derive(Clone, Debug, PartialEq)]
pub enum RawValue {
    /// A whole number.
    Int(i64),
    /// A number.
    Float(f64),
    /// A string.
    Str(String),
    /// A boolean.
    Bool(bool),
}

impl RawValue {
    /// Converts a TOML value; arrays and tables are not parameter values.
    pub(crate) fn from_toml(v: &toml::Value) -> Option<RawValue> {
        match v {
            toml::Value::Integer(i) => Some(RawValue::Int(*i)),
            toml::Value::Float(f) => Some(RawValue::Float(*f)),
            toml::Value::String(s) => Some(RawValue::Str(s.clone())),
            toml::Value::Boolean(b) => Some(RawValue::Bool(*b)),
            _ => None,
        }
    }

    /// The value as TOML, as a config file writes it.
    pub(crate) fn to_toml(&self) -> toml::Value {
        match self {
            RawValue::Int(i) => toml::Value::Integer(*i),
            RawValue::Float(f) => toml::Value::Float(*f),
            RawValue::Str(s) => toml::Value::String(s.clone()),
            RawValue::Bool(b) => toml::Value::Boolean(*b),
        }
    }

    fn describe(&self) -> String {
        match self {
            RawValue::Int(i) => format!("the integer {i}"),
            RawValue::Float(f) => format!("the number {f}"),
            RawValue::Str(s) => format!("the string {s:?}"),
            RawValue::Bool(b) => format!("the boolean {b}"),
        }
    }
}

/// How a parameter enters a run's fingerprint (and so its random stream): see
/// [`RunConfig::fingerprint`].
#[derive(Copy, Clone)]
pub enum Fingerprint {
    /// Not at all: the parameter only says how long to run or how to count.
    Skip,
    /// Always, in declaration order.
    Core,
    /// Only when the run is not the paper's agent, and then only when the function says the parameter
    /// acts (epsilon only under epsilon-greedy), so that the paper's runs keep their random streams and
    /// a parameter without effect does not change a run.
    Variant(fn(&RunConfig) -> bool),
}

/// Where a parameter is written: in every sweep, or only in a sweep that uses it.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum Presence {
    /// A column of every sweep CSV and a key of every manifest.
    Always,
    /// A column and a manifest key only in a sweep where some run gives it a value other than its
    /// default (the baselines' parameters): a sweep of the paper's agent is written byte for byte as
    /// before they existed, and a file without the column reads as the default, which every run of it
    /// had.
    WhenUsed,
}

/// One run parameter: everything the rest of rgoal needs to know of it, made by the declaration in
/// `super::params`.
pub struct Param {
    /// The field, config key and CSV column; the flag is `--` and this with dashes.
    pub name: &'static str,
    /// The field's documentation, which is also the flag's help.
    pub doc: &'static str,
    /// What a flag takes, for help: `N`, `X`, `true|false` or the choices.
    pub value_name: &'static str,
    /// How the parameter enters a run's fingerprint.
    pub fingerprint: Fingerprint,
    /// What the parameter is about: the heading of its flag in `rgoal run --help`.
    pub group: Group,
    /// Whether every sweep writes it.
    pub presence: Presence,
    /// Sets the parameter from a config value; the error says what was expected.
    pub set: fn(&mut RunConfig, &RawValue) -> Result<(), String>,
    /// The parameter's value as a config value, for manifests.
    pub get: fn(&RunConfig) -> RawValue,
    /// The parameter's value as written in CSV columns.
    pub show: fn(&RunConfig) -> String,
    /// Reads a flag's text as a config value.
    pub parse: fn(&str) -> Result<RawValue, String>,
    /// Whether the value can be used: its range, and its agreement with the parameters before it.
    pub check: fn(&RunConfig) -> Result<(), String>,
    pub(crate) hash: fn(&RunConfig, &mut Fnv1a),
}

/// What a run parameter is about, in the order `rgoal run --help` lists the groups.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum Group {
    /// The run's length and its score windows.
    Length,
    /// RGoal's S, T and P.
    Rgoal,
    /// The update's and the policy's numbers and the initial values.
    Learning,
    /// Where episodes start, the pre-training pairs, and the caps.
    Episodes,
    /// The variants of the authors' code.
    Variants,
    /// The methods RGoal is compared with.
    Baselines,
}

impl Group {
    /// The heading of the group's flags.
    pub fn heading(self) -> &'static str {
        match self {
            Group::Length => "Run length and scoring",
            Group::Rgoal => "RGoal (S, T, P)",
            Group::Learning => "Learning",
            Group::Episodes => "Episodes",
            Group::Variants => "Variants",
            Group::Baselines => "Baselines",
        }
    }
}

impl Param {
    /// The flag of `rgoal run` that sets this parameter.
    pub fn flag(&self) -> String {
        format!("--{}", self.name.replace('_', "-"))
    }
}

/// A type a run parameter can have.
pub(crate) trait ParamValue: Sized {
    const VALUE_NAME: &'static str;
    fn from_value(v: &RawValue) -> Result<Self, String>;
    fn to_value(&self) -> RawValue;
    fn show(&self) -> String;
    fn hash(&self, h: &mut Fnv1a);
    fn parse(text: &str) -> Result<RawValue, String>;
}

fn as_unsigned(v: &RawValue, max: u64) -> Result<u64, String> {
    match v {
        RawValue::Int(i) if *i >= 0 && (*i as u64) <= max => Ok(*i as u64),
        RawValue::Int(i) if *i < 0 => Err(format!("expected a non-negative integer, got {i}")),
        RawValue::Int(i) => Err(format!("expected an integer of at most {max}, got {i}")),
        other => Err(format!("expected a non-negative integer, got {}", other.describe())),
    }
}

fn as_float(v: &RawValue) -> Result<f64, String> {
    match v {
        RawValue::Int(i) => Ok(*i as f64),
        RawValue::Float(f) => Ok(*f),
        other => Err(format!("expected a number, got {}", other.describe())),
    }
}

fn parse_int(text: &str) -> Result<RawValue, String> {
    let text = text.trim();
    text.parse::<i64>()
        .map(RawValue::Int)
        .map_err(|_| match text.parse::<i128>() {
            // A whole number, only too large: say so, rather than that it is not one.
            Ok(_) => format!("must be at most {}, got {text}", i64::MAX),
            Err(_) => format!("expected a whole number, got {text:?}"),
        })
}

impl ParamValue for u64 {
    const VALUE_NAME: &'static str = "N";
    fn from_value(v: &RawValue) -> Result<u64, String> {
        as_unsigned(v, i64::MAX as u64)
    }
    fn to_value(&self) -> RawValue {
        RawValue::Int(*self as i64)
    }
    fn show(&self) -> String {
        self.to_string()
    }
    fn hash(&self, h: &mut Fnv1a) {
        h.write_u64(*self);
    }
    fn parse(text: &str) -> Result<RawValue, String> {
        parse_int(text)
    }
}

impl ParamValue for u32 {
    const VALUE_NAME: &'static str = "N";
    fn from_value(v: &RawValue) -> Result<u32, String> {
        as_unsigned(v, u64::from(u32::MAX)).map(|n| n as u32)
    }
    fn to_value(&self) -> RawValue {
        RawValue::Int(i64::from(*self))
    }
    fn show(&self) -> String {
        self.to_string()
    }
    fn hash(&self, h: &mut Fnv1a) {
        h.write_u64(u64::from(*self));
    }
    fn parse(text: &str) -> Result<RawValue, String> {
        parse_int(text)
    }
}

impl ParamValue for f32 {
    const VALUE_NAME: &'static str = "X";
    fn from_value(v: &RawValue) -> Result<f32, String> {
        as_float(v).and_then(|x| {
            let y = x as f32;
            // A finite number past f32's range would become an infinity: say what was written.
            if x.is_finite() && !y.is_finite() {
                return Err(format!(
                    "must be within the range of the 32-bit floats the table holds (about ±3.4e38), got {x:e}"
                ));
            }
            Ok(y)
        })
    }
    fn to_value(&self) -> RawValue {
        // Through the shortest decimal form, so that 0.1f32 is 0.1 and not 0.10000000149011612.
        RawValue::Float(self.to_string().parse().expect("an f32 prints as a number"))
    }
    fn show(&self) -> String {
        self.to_string()
    }
    fn hash(&self, h: &mut Fnv1a) {
        h.write_u64(u64::from(self.to_bits()));
    }
    fn parse(text: &str) -> Result<RawValue, String> {
        // Read as an f32 first, so that a flag gives the same f32 as a parser of f32 would.
        let x = text
            .trim()
            .parse::<f32>()
            .map_err(|_| format!("expected a number, got {text:?}"))?;
        // A finite number past f32's range parses as an infinity: say what was written.
        if x.is_infinite() && text.trim().parse::<f64>().is_ok_and(f64::is_finite) {
            return Err(format!(
                "must be within the range of the 32-bit floats the table holds (about ±3.4e38), got {}",
                text.trim()
            ));
        }
        Ok(RawValue::Float(f64::from(x)))
    }
}

impl ParamValue for f64 {
    const VALUE_NAME: &'static str = "X";
    fn from_value(v: &RawValue) -> Result<f64, String> {
        as_float(v)
    }
    fn to_value(&self) -> RawValue {
        RawValue::Float(*self)
    }
    fn show(&self) -> String {
        self.to_string()
    }
    fn hash(&self, h: &mut Fnv1a) {
        h.write_u64(self.to_bits());
    }
    fn parse(text: &str) -> Result<RawValue, String> {
        text.trim()
            .parse::<f64>()
            .map(RawValue::Float)
            .map_err(|_| format!("expected a number, got {text:?}"))
    }
}

impl ParamValue for bool {
    const VALUE_NAME: &'static str = "true|false";
    fn from_value(v: &RawValue) -> Result<bool, String> {
        match v {
            RawValue::Bool(b) => Ok(*b),
            other => Err(format!("expected true or false, got {}", other.describe())),
        }
    }
    fn to_value(&self) -> RawValue {
        RawValue::Bool(*self)
    }
    fn show(&self) -> String {
        self.to_string()
    }
    fn hash(&self, h: &mut Fnv1a) {
        h.write_u64(u64::from(*self));
    }
    fn parse(text: &str) -> Result<RawValue, String> {
        match text {
            "true" => Ok(RawValue::Bool(true)),
            "false" => Ok(RawValue::Bool(false)),
            other => Err(format!("expected true or false, got {other:?}")),
        }
    }
}

/// The choice enums of [`crate::agent::variant`] as parameters: written by name.
macro_rules! choice_value {
    ($($ty:ty),+ $(,)?) => {$(
        impl ParamValue for $ty {
            const VALUE_NAME: &'static str = <$ty>::NAMES;
            fn from_value(v: &RawValue) -> Result<$ty, String> {
                match v {
                    RawValue::Str(s) => s.parse::<$ty>(),
                    other => Err(format!(
                        "expected one of {}, got {}",
                        <$ty>::CHOICES.iter().map(|c| format!("{c:?}")).collect::<Vec<_>>().join(", "),
                        other.describe()
                    )),
                }
            }
            fn to_value(&self) -> RawValue {
                RawValue::Str(self.to_string())
            }
            fn show(&self) -> String {
                self.to_string()
            }
            fn hash(&self, h: &mut Fnv1a) {
                h.write(self.name().as_bytes());
            }
            fn parse(text: &str) -> Result<RawValue, String> {
                text.parse::<$ty>().map(|c| RawValue::Str(c.name().to_string()))
            }
        }
    )+};
}

choice_value! { Policy, Target, ValueTerm, Start, BetaSchedule, Method, OptionPolicy }

/// Declares the run parameters: the [`RunConfig`] struct with its documentation and `Default`, and
/// [`PARAMS`](super::PARAMS), one [`Param`] per field in declaration order. Used once, in
/// [`super::params`].
macro_rules! run_params {
    ($(
        $(#[doc = $doc:literal])*
        $name:ident: $ty:ty = $default:expr,
            fingerprint: $fp:expr,
            group: $group:expr,
            $(presence: $presence:expr,)?
            check: $check:expr;
    )+) => {
        /// Every parameter of one run. The defaults are the paper's. Declared in `run/params.rs`, which
        /// makes of each field a flag of `rgoal run`, a sweep config key and a CSV column.
        #[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
        #[serde(deny_unknown_fields, default)]
        pub struct RunConfig {
            $($(#[doc = $doc])* pub $name: $ty,)+
        }

        impl Default for RunConfig {
            fn default() -> Self {
                RunConfig { $($name: $default,)+ }
            }
        }

        /// Every run parameter, in the order of the CSV columns and of the grid's axes (the last varies
        /// fastest).
        pub const PARAMS: &[$crate::run::param::Param] = &[$(
            $crate::run::param::Param {
                name: stringify!($name),
                doc: concat!($($doc, "\n",)+),
                value_name: <$ty as $crate::run::param::ParamValue>::VALUE_NAME,
                fingerprint: $fp,
                group: $group,
                presence: $crate::run::param::presence!($($presence)?),
                set: |c, v| {
                    c.$name = <$ty as $crate::run::param::ParamValue>::from_value(v)?;
                    Ok(())
                },
                get: |c| $crate::run::param::ParamValue::to_value(&c.$name),
                show: |c| $crate::run::param::ParamValue::show(&c.$name),
                parse: <$ty as $crate::run::param::ParamValue>::parse,
                check: $check,
                hash: |c, h| $crate::run::param::ParamValue::hash(&c.$name, h),
            },
        )+];
    };
}
pub(crate) use run_params;

/// A parameter's [`Presence`], [`Presence::Always`] unless its declaration says otherwise.
macro_rules! presence {
    () => {
        $crate::run::param::Presence::Always
    };
    ($presence:expr) => {
        $presence
    };
}
pub(crate) use presence;
