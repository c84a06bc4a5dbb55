// CALVIN `selection` (Table 1 of the paper, Appendix E).
// "Move the sliding door to the left, turn off the lightbulb using the switch,
//  or press the button."
F (door_left | switch_off | button_pressed)
