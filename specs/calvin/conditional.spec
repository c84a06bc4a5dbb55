// CALVIN `conditional` (Table 1).
// "Close the drawer, but press the button and turn off the lightbulb using the
//  switch before that."
F drawer_close
  & (!drawer_close U button_pressed)
  & (!drawer_close U switch_off)
