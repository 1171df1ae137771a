//! What every baseline's episode shares: its outcome as it starts, why it must stop, and the
//! transitions it shows its observer.

use crate::agent::{Action, EpisodeEnd, EpisodeLimits, EpisodeOutcome, Mode, Observer, Transition};
use crate::world::{Cell, Landmark};

/// The outcome of an episode before its first step.
pub(crate) fn begun() -> EpisodeOutcome {
    EpisodeOutcome {
        end: EpisodeEnd::Goal,
        steps: 0,
        virtual_transitions: 0,
        calls: 0,
        fault: None,
    }
}

/// Whether an episode must stop here, and why: the run's budget, or the step or virtual cap (checked
/// after every real move, as the reference agent checks them).
pub(crate) fn stopped(out: &EpisodeOutcome, limits: EpisodeLimits) -> Option<EpisodeEnd> {
    if out.steps >= limits.budget {
        Some(EpisodeEnd::Budget)
    } else if out.steps >= limits.max_steps {
        Some(EpisodeEnd::StepCap)
    } else if out.virtual_transitions >= limits.max_virtual {
        Some(EpisodeEnd::VirtualCap)
    } else {
        None
    }
}

/// Marks an episode whose update broke an entry (NaN or infinite): the run must stop.
pub(crate) fn broke(out: &mut EpisodeOutcome, at: (Cell, Landmark, Action, f32)) {
    out.end = EpisodeEnd::NonFinite;
    out.fault = Some(at);
}

/// One transition of a baseline, as its observer sees it.
#[derive(Copy, Clone, Debug)]
pub(crate) struct Step {
    pub(crate) s: Cell,
    pub(crate) g: Landmark,
    pub(crate) a: Action,
    pub(crate) r: f32,
    pub(crate) s2: Cell,
    pub(crate) g2: Landmark,
    pub(crate) a2: Action,
    /// 1 inside a subtask (an option, a Navigate), else 0.
    pub(crate) depth: usize,
    pub(crate) updated: bool,
}

/// Shows a transition to the observer, if it wants them.
#[inline]
pub(crate) fn see<O: Observer>(observer: &mut O, t: Step) {
    if O::TRANSITIONS {
        observer.transition(&Transition {
            mode: Mode::Real,
            s: t.s,
            g: t.g,
            a: t.a,
            r: t.r,
            s2: t.s2,
            g2: t.g2,
            a2: t.a2,
            depth: t.depth,
            updated: t.updated,
        });
    }
}
