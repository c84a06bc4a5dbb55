// CALVIN single behaviour `door_left` (the DynaGuide-style goal-selection experiment).
F door_left
