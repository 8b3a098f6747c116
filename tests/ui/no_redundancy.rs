#[derive(kinsym_derive::Solver)]
#[kinsym(robot = "planar3r", task = "planar-pose", objective = "sin_sq(2,3)")]
struct Arm;

fn main() {}
