// CALVIN single behaviour `button_pressed` (the DynaGuide-style goal-selection experiment).
// Both button_on and button_off are this label: the same movement.
F button_pressed
