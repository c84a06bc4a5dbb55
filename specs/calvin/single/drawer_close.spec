// CALVIN single behaviour `drawer_close` (the DynaGuide-style goal-selection experiment).
F drawer_close
