#[derive(kinsym_derive::Solver)]
#[kinsym(robot = "planar:r1,1,1", objective = "sin_sq(2,3)")]
struct Arm;

fn main() {}
