// CALVIN `chained` (Table 1).
// "Press the button, then move the sliding door to the right, then turn off the
//  lightbulb using the switch, then close the drawer."
// X F: each step must come strictly after the previous one. Not stutter
// invariant in general, but it is relative to CALVIN's Σ_M (one label at a time).
F (button_pressed & X F (door_right & X F (switch_off & X F drawer_close)))
