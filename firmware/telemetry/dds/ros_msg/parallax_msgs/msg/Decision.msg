# One decision of Parallax's frozen DQN policy (a 7 -> 32 -> 32 -> 5 MLP): the state it saw,
# its Q-values, the action it chose and the body velocity that action became (paper Eq. 6-7).
# Published on rt/parallax/decision once per decision (10 Hz by default).

# stamp: when the camera frame the decision was made from was captured; frame_id: base_link.
std_msgs/Header header

# Decisions made since the firmware started; a gap means telemetry dropped some.
uint64 decision_index

# The policy's normalised input (firmware/control/state_builder.hpp): [0..4] nearest
# obstacle distance per image sector (left to right) / max range, [5] goal distance / goal
# range, [6] heading error to the goal / pi.
float32[7] state

# The policy's output: one Q-value per action, in action order.
float32[5] q_values

# Index of the chosen action (firmware/control/actions.hpp): 0 turns hardest left, 2 goes
# straight, 4 turns hardest right.
uint8 action

# Body velocity commanded for this decision (m/s and rad/s, counter-clockwise positive),
# before the safety supervisor's speed scale.
float64 linear_velocity
float64 angular_velocity
