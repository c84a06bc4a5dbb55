// CALVIN single behaviour `drawer_open` (the DynaGuide-style goal-selection experiment).
F drawer_open
