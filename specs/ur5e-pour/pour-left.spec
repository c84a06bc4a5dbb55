// UR5e pouring, single-behaviour mode selection (§5.3): pour into the left bowl.
F pour_left
