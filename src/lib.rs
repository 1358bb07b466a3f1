//! shockbed: shock waves driving gas through granular media.
