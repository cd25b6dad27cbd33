//! Ballistic scenes: the bullet library (`bullet`), and (deck/ballistic.rs) the projectiles
//! and plate stacks a deck places with it.

pub mod bullet;
pub mod outcome;
