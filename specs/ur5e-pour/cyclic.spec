// UR5e pouring `cyclic` (§5.3): alternate forever between pouring left and right.
G F (pour_left & X F pour_right)
