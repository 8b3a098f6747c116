#[derive(kinsym_derive::Solver)]
#[kinsym(robot = "planar3r", objective = "sin_sq(2,3)")]
#[kinsym(robot = "planar4r")]
struct Arm;

fn main() {}
