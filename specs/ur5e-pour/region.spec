// UR5e pouring `region` (§5.3): pour into the right bowl while keeping the arm
// out of an unsafe region: a disc in the table plane between the box and the
// right bowl (scenes/ur5e_pour.xml's "unsafe_region"; metres).
let unsafe_region = norm([tcp_pos[0] - 0.14, tcp_pos[1] - 0.30]) < 0.05;
F pour_right & G !unsafe_region
