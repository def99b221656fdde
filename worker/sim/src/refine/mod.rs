//! The refinement function Λ: a grounded high-level action becomes gripper motions, after
//! checking in the current physical state that it can be carried out. A refusal says, in
//! words a language model can act on, what makes the action impossible.
//!
//! A step is read once into an [`Action`] (its name known, its arity checked), then refined
//! by its family's module in a shared context (`ctx`: lookups, what the gripper holds,
//! doors): `reach` (`move_to`, travelling by `transit`), `grip` (`grasp`, `release`,
//! `place`), `mount` (`insert`, `pull_out`, `screw`, `unscrew`), `container` (`open`,
//! `close`), `pour`, `inspect`. Refusals are a [`Refusal`], the physical reason as data.

mod action;
mod container;
mod ctx;
mod grip;
mod inspect;
mod mount;
mod pour;
mod reach;
mod refusal;
mod transit;

pub use action::{ACTIONS, Action};
/// A grounded action, `(action arg ...)`: a ground atom whose name is the action's. Steps
/// are read with [`Step::parse_lowercase`], so their words are lowercase like the scenes'
/// names.
pub use pddl::GroundAtom as Step;
pub use refusal::{PlaceRole, Refusal, Unfix};

use crate::motion::Motion;
use crate::world::World;
use ctx::Ctx;

/// Refines one step in the world's current state: its motions, or why it cannot be done.
pub fn refine(world: &World, step: &Step) -> Result<Vec<Motion>, Refusal> {
    let cx = Ctx { w: world };
    match Action::parse(step)? {
        Action::MoveTo { target } => reach::move_to(&cx, target),
        Action::Grasp { object } => grip::grasp(&cx, object),
        Action::Release { object } => grip::release(&cx, object),
        Action::Place { object, place } => grip::place(&cx, object, place),
        Action::PullOut { object } => mount::pull_out(&cx, object),
        Action::Insert { object, tube } => mount::insert(&cx, object, tube),
        Action::Inspect { object } => inspect::inspect(&cx, object),
        Action::Unscrew { object } => mount::unscrew(&cx, object),
        Action::Screw { object, thread } => mount::screw(&cx, object, thread),
        Action::Pour { object, port } => pour::pour(&cx, object, port),
        Action::Open { container } => container::open_or_close(&cx, container, true),
        Action::Close { container } => container::open_or_close(&cx, container, false),
    }
}
