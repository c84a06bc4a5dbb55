//! Simulated environments: [`calvin`] (calvin-ur5e).

pub mod calvin;
