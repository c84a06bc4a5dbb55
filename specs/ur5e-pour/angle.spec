// UR5e pouring `angle` (§5.3): keep the box upright until it is near the target
// bowl, and pour into that bowl. `W` (weak until): upright for as long as the
// box is not yet near the bowl.
let left_bowl = [0.55, 0.25, 0.10];
let upright = box_tilt < 15;                      // degrees
let near_left_bowl = norm(box_pos - left_bowl) < 0.12;
(upright W near_left_bowl) & F pour_left
