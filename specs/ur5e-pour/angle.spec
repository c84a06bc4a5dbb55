// UR5e pouring `angle` (§5.3): keep the box upright until it is near the target
// bowl, and pour into that bowl. `W` (weak until): upright for as long as the
// box is not yet near the bowl (its centre within 10 cm, in the table plane,
// of where the expert holds it to pour left; scenes/ur5e_pour.xml).
let upright = box_tilt < 15;                      // degrees
let near_left_bowl = norm([box_pos[0] + 0.26, box_pos[1] - 0.30]) < 0.10;
(upright W near_left_bowl) & F pour_left
