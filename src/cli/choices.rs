//! The flag forms of the library's choices: `--kind`, `--effect`, `--maps` and `--x-scale`. Each value's help speaks
//! of the other flags, which is the command line's business, so the enums clap reads are written here,
//! and each converts to the library's own by an exhaustive match: a value added to the library's enum
//! does not compile here until it has a flag.

use rgoal::analysis::compare::MapsAs;
use rgoal::figures::effect::Effect;
use rgoal::figures::figure::{Kind, XScale};

/// `--kind`: what `rgoal plot` draws ([`Kind`]).
#[derive(Copy, Clone, Debug, Default, PartialEq, Eq, clap::ValueEnum)]
pub(crate) enum KindFlag {
    /// Learning curves: episodes per step against real steps (`summary.csv`).
    #[default]
    Curves,
    /// Each run's metric (`metrics.csv`; the final score unless `--metric` says otherwise) against the
    /// parameter `--x`: the mean over seeds and its interval per value, a line per value of the other
    /// axes.
    Final,
    /// The mean metric over seeds in a cell per pair of values of `--x` and `--y`, annotated; a panel
    /// per value of `--facet`.
    Heatmap,
    /// The effect of `--by` (each value against `--baseline`: a ratio or a difference of means) on the
    /// metric against `--x`, a line per value of the other axes, with 95% intervals and a line at no
    /// effect.
    Effect,
}

impl From<KindFlag> for Kind {
    fn from(k: KindFlag) -> Kind {
        match k {
            KindFlag::Curves => Kind::Curves,
            KindFlag::Final => Kind::Final,
            KindFlag::Heatmap => Kind::Heatmap,
            KindFlag::Effect => Kind::Effect,
        }
    }
}

/// `--effect`: what an effect is ([`Effect`]).
#[derive(Copy, Clone, Debug, Default, PartialEq, Eq, clap::ValueEnum)]
pub(crate) enum EffectFlag {
    #[default]
    Ratio,
    Difference,
}

impl From<EffectFlag> for Effect {
    fn from(e: EffectFlag) -> Effect {
        match e {
            EffectFlag::Ratio => Effect::Ratio,
            EffectFlag::Difference => Effect::Difference,
        }
    }
}

/// `--maps`: where a comparison's maps come from ([`MapsAs`]).
#[derive(Copy, Clone, Debug, Default, PartialEq, Eq, clap::ValueEnum)]
pub(crate) enum MapsFlag {
    /// Generated maps are replicates (draws of a generator, whose layouts vary), map files are fixed.
    #[default]
    Auto,
    /// The maps are the maps of interest: the intervals resample runs within each map (a stratum).
    Fixed,
    /// The maps are a sample of layouts: the intervals resample maps (within each generator setting,
    /// its size and landmark count), then runs within the drawn maps.
    Replicates,
}

impl From<MapsFlag> for MapsAs {
    fn from(m: MapsFlag) -> MapsAs {
        match m {
            MapsFlag::Auto => MapsAs::Auto,
            MapsFlag::Fixed => MapsAs::Fixed,
            MapsFlag::Replicates => MapsAs::Replicates,
        }
    }
}

/// `--x-scale`: how the x axis of kind final and effect places its values ([`XScale`]).
#[derive(Copy, Clone, Debug, PartialEq, Eq, clap::ValueEnum)]
pub(crate) enum XScaleFlag {
    /// Each value that ran at its own tick, evenly apart (the default where the values are not evenly
    /// spaced: depth 0, 1, 4, 100).
    Categorical,
    /// The values at their numbers (the default where they are evenly spaced).
    Linear,
    /// The values at their logarithms (every value must be positive), as --log-x.
    Log,
}

impl From<XScaleFlag> for XScale {
    fn from(x: XScaleFlag) -> XScale {
        match x {
            XScaleFlag::Categorical => XScale::Categorical,
            XScaleFlag::Linear => XScale::Linear,
            XScaleFlag::Log => XScale::Log,
        }
    }
}

#[cfg(test)]
mod tests {
    use clap::ValueEnum;

    use super::*;

    /// Each flag's value converts to the library's value of the same name, and the defaults agree.
    #[test]
    fn every_flag_value_is_the_library_value_of_its_name() {
        for k in KindFlag::value_variants() {
            let name = k.to_possible_value().unwrap().get_name().to_string();
            assert_eq!(format!("{:?}", Kind::from(*k)).to_lowercase(), name);
        }
        for e in EffectFlag::value_variants() {
            let name = e.to_possible_value().unwrap().get_name().to_string();
            assert_eq!(Effect::from(*e).to_string(), name);
        }
        for m in MapsFlag::value_variants() {
            let name = m.to_possible_value().unwrap().get_name().to_string();
            assert_eq!(format!("{:?}", MapsAs::from(*m)).to_lowercase(), name);
        }
        for x in XScaleFlag::value_variants() {
            let name = x.to_possible_value().unwrap().get_name().to_string();
            assert_eq!(XScale::from(*x).to_string(), name);
        }
        assert_eq!(Kind::from(KindFlag::default()), Kind::default());
        assert_eq!(Effect::from(EffectFlag::default()), Effect::default());
        assert_eq!(MapsAs::from(MapsFlag::default()), MapsAs::default());
    }
}
