#[derive(kinsym_derive::Solver)]
#[kinsym(robot = "planar3r", objective = "sin(q2)^2 + sinh(q3)")]
struct Arm;

fn main() {}
