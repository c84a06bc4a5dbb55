// CALVIN `region` (Table 1).
// "Turn off the lightbulb using the switch while keeping the robot arm out of
//  the unsafe region."
// The region is a box in the desk frame (metres), centre c and half-sizes h; the
// predicate's robustness is the L∞ distance into the box. Keep it in sync with
// the marker `unsafe_region` drawn in scenes/calvin_ur5e.xml (a test checks it).
// It sits on the direct path from the neutral pose to the switch.
let c = [-0.18, 0.16, 0.82];
let h = [0.06, 0.06, 0.06];
let unsafe_region =
    max(abs(tcp_pos[0] - c[0]) - h[0],
        abs(tcp_pos[1] - c[1]) - h[1],
        abs(tcp_pos[2] - c[2]) - h[2]) < 0;
F switch_off & G !unsafe_region
