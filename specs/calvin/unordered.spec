// CALVIN `unordered` (Table 1).
// "Move the sliding door to the left, turn off the lightbulb using the switch,
//  and press the button in any order."
F door_left & F switch_off & F button_pressed
