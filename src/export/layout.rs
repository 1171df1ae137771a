//! Which optional groups of parameter columns a file has ([`ParamLayout`]): a generated map's settings,
//! and the parameters written only where used. Rows in memory always hold every parameter; a file is
//! written in its sweep's layout and read back into the full one.

use crate::run::{Param, Presence};

/// Which optional groups of columns a file's rows have: a generated map's parameters (in the CSVs of a
/// sweep with a generated map), and the parameters written only where used ([`Presence::WhenUsed`]:
/// the baselines' `method` and its settings, in a sweep that runs a baseline). A file is written in its
/// sweep's layout, so that a sweep of the paper's agent is written byte for byte as before the
/// baselines existed; a reader fills in the parameters a file lacks with their defaults, which every
/// run of that file had.
#[derive(Copy, Clone, Debug, Default, PartialEq, Eq, Hash)]
pub struct ParamLayout {
    /// The generator's settings after `map`.
    pub generator: bool,
    /// The parameters of [`Presence::WhenUsed`].
    pub methods: bool,
}

impl ParamLayout {
    /// A map file, the paper's agent: `map` and the parameters every sweep writes.
    pub const PLAIN: ParamLayout = ParamLayout {
        generator: false,
        methods: false,
    };
    /// A generated map, the paper's agent.
    pub const GENERATED: ParamLayout = ParamLayout {
        generator: true,
        methods: false,
    };

    /// This layout with the parameters written only where used, or without them.
    pub fn with_methods(self, methods: bool) -> ParamLayout {
        ParamLayout { methods, ..self }
    }

    /// This layout as rows hold it in memory: with every parameter.
    pub fn in_memory(self) -> ParamLayout {
        self.with_methods(true)
    }

    /// Whether this layout has a column for parameter `p`.
    pub(super) fn has(self, p: &Param) -> bool {
        self.methods || p.presence == Presence::Always
    }
}
