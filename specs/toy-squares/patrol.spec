// Toy Squares patrol (a recurrence spec, beyond the paper's table): visit red
// and yellow, each infinitely often. An episode counts as satisfied after two
// full cycles through the accepting state.
G F at_red & G F at_yellow
