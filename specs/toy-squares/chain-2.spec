// Toy Squares chain of automaton distance 2: visit blue, yellow, in order
// (each visit strictly after the previous one: X F).
F (at_blue & X F at_yellow)
