#[derive(kinsym_derive::Solver)]
#[kinsym(robot = "planar7x", objective = "sin_sq(2,3)")]
struct Arm;

fn main() {}
