//! shockbed: shock waves driving gas through granular media.
pub mod parcels;
