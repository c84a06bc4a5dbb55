//! Simulated environments: [`calvin`] (calvin-ur5e, MuJoCo) and [`toy`] (toy-squares).

pub mod calvin;
pub mod toy;
