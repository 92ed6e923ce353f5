//! The live-scene interface of `tsl play`: what a person (or a script, or a replay) does to a
//! scene ([`LiveInput`]), what a scene is ([`LiveScene`], implemented by each task), what it
//! looks like ([`Picture`]) and what a recording of a session holds ([`SessionHeader`], [`Tick`]).
//! Depends on serde and the workspace's seeded random stream only.

pub mod live;
pub mod picture;

pub use live::{
    LiveInput, LiveScene, RecordedTick, SESSION_FORMAT, SessionHeader, Tick, agent_index, start_rng, tagged_state,
};
pub use picture::{Colour, Picture, Shape, Solid, SolidShape, Window};
