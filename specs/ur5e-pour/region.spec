// UR5e pouring `region` (§5.3): pour into the right bowl while keeping the arm
// out of an unsafe region (a disc in the table plane, metres).
let unsafe_region = norm([tcp_pos[0] - 0.45, tcp_pos[1] - 0.0]) < 0.08;
F pour_right & G !unsafe_region
