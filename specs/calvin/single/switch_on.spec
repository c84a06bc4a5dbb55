// CALVIN single behaviour `switch_on` (the DynaGuide-style goal-selection experiment).
F switch_on
