// CALVIN single behaviour `door_right` (the DynaGuide-style goal-selection experiment).
F door_right
