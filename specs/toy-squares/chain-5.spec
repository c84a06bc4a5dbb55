// Toy Squares chain of automaton distance 5: visit blue, yellow, green, red, blue, in order
// (each visit strictly after the previous one: X F).
F (at_blue & X F (at_yellow & X F (at_green & X F (at_red & X F at_blue))))
