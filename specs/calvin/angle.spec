// CALVIN `angle` (Table 1).
// "Move the sliding door to the right while keeping the TCP tilted near 20
//  degrees."
let tcp_tilt_20deg = abs(tcp_tilt - 20) < 5;   // degrees
F door_right & G tcp_tilt_20deg
