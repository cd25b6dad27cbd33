//! Ballistic scenes: the bullet library (`bullet`).

pub mod bullet;
