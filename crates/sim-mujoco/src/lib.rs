//! MuJoCo worlds that drive HSOME.
