// Toy Squares rich spec (Appendix C of the paper): red and blue in either order,
// then one of two sequences (yellow, blue, green, yellow or green, blue, yellow,
// green), always avoiding the unsafe regions.
// The unsafe regions are two discs (centre, radius) in map coordinates; the
// robustness of `unsafe_regions` is the depth into the nearer disc. Keep them in
// sync with the toy-squares environment.
let unsafe_regions = min(norm(pos - [0.0, 0.55]) - 0.15,
                         norm(pos - [0.0, -0.55]) - 0.15) < 0;
F (F at_red & F at_blue
   & F (F (at_yellow & F (at_blue & F (at_green & F at_yellow)))
        | F (at_green & F (at_blue & F (at_yellow & F at_green)))))
  & G !unsafe_regions
