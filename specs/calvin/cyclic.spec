// CALVIN `cyclic` (Table 1): a recurrence property.
// "Repeatedly open the drawer, turn on the lightbulb using the switch, close the
//  drawer, and turn off the lightbulb using the switch in order."
G F (drawer_open & X F (switch_on & X F (drawer_close & X F switch_off)))
