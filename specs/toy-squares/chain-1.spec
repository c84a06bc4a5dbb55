// Toy Squares chain of automaton distance 1: visit blue.
F at_blue
