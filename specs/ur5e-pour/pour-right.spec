// UR5e pouring, single-behaviour mode selection (§5.3): pour into the right bowl.
F pour_right
