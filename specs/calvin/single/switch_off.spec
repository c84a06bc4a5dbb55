// CALVIN single behaviour `switch_off` (the DynaGuide-style goal-selection experiment).
F switch_off
