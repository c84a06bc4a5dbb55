// CALVIN `branched` (Table 1).
// "Press the button or turn off the lightbulb using the switch, then close the
//  drawer, then do the remaining option."
F (button_pressed & X F (drawer_close & X F switch_off))
  | F (switch_off & X F (drawer_close & X F button_pressed))
