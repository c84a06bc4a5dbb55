// CALVIN `gripper` (Table 1).
// "Close the drawer while keeping the gripper open."
let gripper_open = gripper_width > 0.06;   // metres; the 2F-85 opens to 0.085
F drawer_close & G gripper_open
