# Penalty contact of the drone (a 0.20 m quadrotor on four skid corners) with the landing pad /
# the target's top face (moving and rotating with the deck), the target's sides and the ground.
# Per unit mass, like the rest of the simulator. Chosen for a soft, non-bouncing touchdown:
#   4 corners x 1500 1/s^2 = 6000 1/s^2: a resting drone with idle motors (T_min = 2 m/s^2)
#   sinks (9.81 - 2) / 6000 = 1.3 mm into the pad (<= 1 cm); with its motors off, 1.6 mm.
#   4 x 40 1/s = 160 1/s = 2 sqrt(6000) * 1.03: critically damped, no bounce.
#   Both stay well inside RK4's stability at the 5 ms sub-step (w_n h = 0.39, c h = 0.8).
enabled: true
skid_stiffness: 1500.0   # 1/s^2 per corner
skid_damping: 40.0       # 1/s per corner
friction: 0.6            # rubber skid feet on a painted metal deck / asphalt (mu 0.5-0.8)
slip_speed: 0.02         # m/s; below it friction is viscous: 0.6 x 7.8 / 0.02 = 234 1/s (h x 234 = 1.2,
                         # stable in RK4), a creep of ~6 mm/s down a 10 deg deck
body_stiffness: 3000.0   # 1/s^2, the 0.12 m collision sphere against the target's sides
body_damping: 80.0       # 1/s
gate: 0.5                # m; farther than this from the target and the ground: no contact test
# Attitude in contact. The skids' friction torque, mu g x 0.08 m = 0.47 m^2/s^2 per unit mass,
# is far above the yaw torque a 1 kg quadrotor's rotors give at idle, so a drone idling on the
# pad turns with the deck and settles flat on it; with hover thrust its rate loop wins.
hold_thrust: 4.0         # m/s^2; at or below: the contact holds the attitude (idle is 2.0)
free_thrust: 7.0         # m/s^2; from here up the commanded rates are achieved; linear between
align_rate: 20.0         # 1/s; a held drone's skids settle flat onto the surface in ~0.1 s
