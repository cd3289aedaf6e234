# Stepping and Stopping Control Systems (paper §II). Heights are CoM heights above the support
# sole; foot-task gains are accelerations per metre (1/s²) and per m/s (1/s).
defaults:
  - base_controller
  - _self_

name: default
control_hz: 100          # Hz, torque updates; the physics steps at backend.timestep
gravity: ${gravity}      # m/s², the controllers' model (conf/config.yaml)

balance:                 # support-foot balance law, shared by both control systems
  height_kp: 60.0       # 1/s²
  height_kd: 15.0        # 1/s
  orient_kp: 400.0       # N·m/rad, torso attitude
  orient_kd: 40.0        # N·m·s/rad
  yaw_kp: 100.0          # N·m/rad
  yaw_kd: 10.0           # N·m·s/rad
  friction: 0.7          # assumed friction coefficient (the floor's is 1.0)
  yaw_friction_radius: 0.03   # m: yaw moment ≤ friction·N·this (torsional-friction estimate)
  cop_margin: 0.01       # m from the sole edge
  min_normal_force: 0.5  # × weight
  max_normal_force: 3.0  # × weight
  contact_damping: 20.0  # 1/s
  regularization: 0.001  # Tikhonov weight of the inverse-dynamics solve
  reach: 0.94            # fraction of the leg length a leg may extend to

swing:
  clearance: 0.06        # m above the start height
  depth: 0.02            # m below the floor at the end of the path
  rise_fraction: 0.4
  travel_fraction: 0.85
  touchdown_force: 5.0   # N
  min_touchdown_fraction: 0.4
  foot_clearance: 0.03   # m between the swing and support soles
  crossing_distance: 0.17  # m ahead/behind the support sole before a tandem or crossing step
                           # goes sideways (half a foot + the shin radius + 3 cm)
  tandem_x_fraction: 0.7  # a tandem step (ahead of or behind the support foot) moves along x
                           # in this fraction of the travel. 0.6 (stops 29-38): for a spot well
                           # ahead and beyond the support sole (a push forward and toward the
                           # support side) the knee straightens before the sideways move, the
                           # leg swings round from the hip (into the support thigh at 400 N and
                           # 342 deg) and the sole lands yawed 65 deg at 350 N and 330. 0.7, pure
                           # LIPM: 139 -> 145 of the 180 test pushes; on-line RBF (seeds 0/1/2)
                           # 92.3/92.6/94.3 -> 94.1/93.1/94.0 % (README, "A slower kick ahead")
  tandem_x_fraction_behind: 0.6  # the same for a tandem step behind the support foot (null:
                           # tandem_x_fraction); 0.6 keeps the backward steps as they were
  # A crossing step (target beyond the support foot's far side) passes in front of it, high:
  crossing_duration: 0.3   # s, decision event to the end of a crossing path
  crossing_clearance: 0.1  # m, sole above the floor while it goes sideways
  crossing_lift_fraction: 0.35  # of crossing_duration: risen, and ahead of the support sole
  crossing_over_fraction: 0.7   # of crossing_duration: across; then down onto the target
  retarget_tolerance: 0.002  # m, smaller target changes do not re-plan the path
  max_step: 0.55         # m, farthest landing spot from the support sole (a straight leg beyond)
  max_step_behind: null  # m, the same straight behind it (the hip extends to 40 deg, flexes to
                         # 110): behind the sole the reach is a half-ellipse with this semi-axis
                         # along x and max_step across. null: max_step (a half-circle)
  duration: 0.23         # s, decision event to the end of the swing path, for a step whose foot
                         # travels long_travel or more (a crossing step: crossing_duration).
                         # Pure LIPM, one fixed time for every step: 0.25 s 58 of the 180 test
                         # pushes, 0.23 s 83, 0.21 s 92, but at 0.21 s no 15 x 15 grid offset
                         # stops 550 N forward (the step is too short)
  short_duration: 0.23   # s, the same for a step of short_travel or less; linear in between. The
                         # choice is made at the decision event. Off (= duration) by default:
                         # 0.2 s lifts pure LIPM from 83 to 92 of the 180 test pushes (a random
                         # 180: 86 -> 97), but 150 N at -45 deg loses its capture points on the
                         # 5 x 5 grid (docs/history.md)
  short_travel: 0.1      # m the swing foot travels
  long_travel: 0.5       # m
  follow_up_duration: 0.37  # s, decision to the end of the path of an ordinary follow-up step
                         # (trial.max_steps > 1; null: the first step's rule above). A follow-up
                         # swings at once from a lifted trailing foot, often from behind or
                         # across the support leg: in 0.23 s the leg's fast extension pitches
                         # the torso and lifts the new support foot. Up to 3 steps, stopped
                         # within 3 of the 180 test pushes, LIPM / GP / kNN / cubic: 0.23 s
                         # 160 / 169 / 169 / 169, 0.28 164 / 174 / 172 / 168, 0.34 167 / 172 /
                         # 172 / 168, 0.37 164 / 176 / 171 / 171, 0.4 166 / 172 / 170 / 170;
                         # random set LIPM / GP / kNN 159 / 168 / 169 at 0.23, 163 / 172 / 170
                         # at 0.37; on-line full circle, no fall after learning, seeds 0-3:
                         # 97.9 / 98.6 / 97.5 / 98.8 % at 0.23, 99.3 / 98.6 / 98.3 / 98.7 at
                         # 0.37 (README, stop 43)

stepping:                # π_step: balance, then the capture step
  _target_: pushrec.controllers.stepping.SteppingControlSystem
  trigger_speed: 0.15    # m/s, horizontal CoM speed that starts the capture step
  com_height: ${trial.com_height}  # m, the initial posture's (conf/config.yaml)
  balance_cop_gain: 2.0  # β before the decision event (DCM law)
  step_distance: 0.3     # m: during the swing the support CoP steers the capture point to
                         # touch down this far from the support sole (clear of it)
  swing_cop_gain_range: [-3.0, 1.0]  # β limits during the swing
  track_step: true       # during an ordinary step's swing the support CoP sends ξ at
                         # touchdown onto the desired step (a 2-D DCM solve, clamped to the
                         # sole); the query still predicts the LIPM point with the β law above.
                         # false: the β law steers the swing too (README, "Capture before attitude")
  task_scaling: false    # true: the swing foot's task is scaled down where it would drive a
                         # joint torque past its limit (the torques the support wrench needs
                         # come first); false: the actuators clip what the solve asks for, and
                         # in a crossing swing the support foot rolls. true lifts pure LIPM
                         # from 97 to 104 of the 180 test pushes but GP / kNN from 121 / 121 to
                         # 119 / 120 and on-line RBF post from 91.3 to 89.1 % (the scaled foot
                         # lags and lands short; README, "Torque limits in the swing")
  crossing: true         # a push towards the support side gets a crossing step (on the first
                         # step, hop.enabled below puts a hop in its place); false: the
                         # swing rule's nearest spot, a tandem step ahead of the support shin
                         # (with trial.max_steps > 1 the next step, with the other foot, then
                         # goes to that side: README, "Recovery in more than one step")
  crossing_window: 0.0   # s after the decision event a later query may still turn an ordinary
                         # step into a crossing one (its LIPM point now beyond the support sole);
                         # 0: off. 0.05 lifts the oracle's right sector from 21 to 24 of 45 but
                         # the learned from 123 to 113 of 180 (GP; README, "Capture before attitude")
  crossing_landing: [0.12, 0.17]  # m ahead of and across the support sole: during a crossing
                         # step the support CoP steers ξ here, where the legs can cross
  crossing_yaw:          # heading law during a crossing step (it must turn the torso): the
                         # sole's corner contacts are 0.11 m from its centre
    kp: 300.0            # N·m/rad
    kd: 30.0             # N·m·s/rad
    friction_radius: 0.09  # m
  crossing_turn: 30.0    # degrees: a crossing step turns the torso so that the swing hip
                         # leads and the thighs pass each other (hip yaw range ±40°)
  far_side_turn: false   # true: an ordinary step whose landing spot moves beyond the support
                         # sole's far edge while it swings (a push forward and toward the support
                         # side: the legs cross, but the first query's spot was not beyond) turns
                         # the torso by crossing_turn too, with crossing_yaw's heading law.
                         # Without it the torso yaws freely the wrong way (~45°, the swing hip
                         # falls back) and the thighs collide. Measured, left off (README, "A
                         # turn for far-side steps"): pure LIPM 134 -> 136 of the 180 test
                         # pushes (random set 134 -> 136), GP / kNN / cubic 156 / 156 / 146 ->
                         # 158 / 157 / 149,
                         # full circle with 3 steps no fall 94.9 -> 96.9 %, but on-line RBF
                         # (seeds 0/1/2) 92.3/92.6/94.3 -> 92.9/90.9/92.2 % and the 3-step
                         # logistic margin's held-out AUC 0.929/0.918/0.919 -> 0.900/0.896/0.896
  far_side_turn_time: 0.1  # s over which that turn is made, from the tick its spot moves across
  hop:                   # a push towards the support side (the crossing rule's) gets a hop on
    enabled: true        # the support foot instead (pushrec/controllers/hop.py; false: the
                         # crossing or tandem step). Pure LIPM, the 180 test pushes: 97 -> 133
                         # stopped, the right sector 2 -> 37 of 45 (README, "A hop toward the
                         # stance side")
    follow_up: true      # a follow-up step (trial.max_steps > 1) may be a hop too (false: first
                         # steps only; pure LIPM with 3 steps 154 | 150 of the 180 test pushes)
    max_ahead: 0.3       # m: no hop where the LIPM point lies farther ahead of the support
    max_behind: 0.2      # sole's centre, or behind it (null: no limit); the crossing step,
                         # which lands ahead, does better there. 0.2 and [50, 180] below until
                         # stop 39; with the slower kick ahead (swing.tandem_x_fraction 0.7)
                         # 0.3 and [40, 180] lift the full circle with 3 steps from 96.7 to
                         # 98.1 % without a fall and on-line RBF seed 0 from 94.1 to 96.0 %
                         # (README, "A slower kick ahead")
    directions: [40.0, 180.0]  # degrees: the CoM velocity's direction, from the heading
                         # toward the support side (90: straight at it), within which a push
                         # may get a hop (null: any); forward of 40 the crossing step does
                         # better (the 15 x 15 grid at 324 deg, 300 / 400 / 500 N: 22 / 0 / 0
                         # capture points with a hop, 59 / 10 / 3 crossing; stop 38)
    window: 0.05         # s after the decision event a later query may still start one
    push_time: 0.06      # s of push-off
    push_acc: 5.0        # m/s², upward CoM acceleration asked for in the push-off
    flight_time: 0.14    # s, takeoff to the end of the landing path; the sole moves sideways
                         # over all of it. 0.12 (stops 33-35): the sole meets the floor before
                         # its sideways move ends and lands where it likes (350 N at 270 deg:
                         # desired-to-actual slope 0.40 sideways, step error 9.1 cm; 0.14: 1.7
                         # cm; 0.16: 0.4 cm, but fewer capture points: README, "Where the hop lands")
    flight_time_forward: 0.15  # s added to flight_time per m the sole travels forward (along
                         # the heading), chosen at takeoff: the support hip's pitch drives that
                         # travel, and in 0.14 s it asks for up to 4x its torque limit; the sole
                         # scuffs along the floor and lands 5 cm out (400 N at 306 deg). 0: off.
                         # Pure LIPM 134 -> 139 of the 180 test pushes, with 3 steps 156 -> 159
                         # (README, "A longer hop forward")
    clearance: 0.03      # m the sole rises above the floor
    rise_fraction: 0.4   # of flight_time: risen
    down_fraction: 0.6   # of flight_time: the descent starts; a sole contact from then on is
                         # the landing (one before it a scuff: 0.04 s after takeoff instead,
                         # PyBullet's right sector 29 -> 15 of 45, MuJoCo's the same 37)
    depth: 0.02          # m below the floor at the end of the path
    hold_kp: 400.0       # 1/s², the free leg's joint PD during the flight
    hold_kd: 40.0        # 1/s
    free_lift: 0.03      # m the flight's joint PD raises the free sole, relative to the torso, so
                         # that it stays clear of the floor when the body drops into the landing
                         # (0: held where it was; with flight_time 0.14 pure LIPM 129 -> 134 of
                         # the 180 test pushes, 150 N at 225 deg 0 -> 37 capture points)
    predict_flight: true # the push-off's queries predict the capture point at the planned floor
                         # contact, ballistic in the air (no CoP acts there); false: the LIPM on
                         # the push-off's CoP all the way to the end of the landing path (stops
                         # 33-35; 4 cm farther out at 350 N to the right). With flight_time 0.14
                         # and free_lift (stop 36): pure LIPM 133 -> 134 of the 180 test pushes,
                         # GP / kNN 153 / 151 -> 156 / 156, oracle 173 -> 175, step error 2.7 ->
                         # 1.8 cm (README, "Where the hop lands")
  foot: {kp: 900.0, kd: 60.0, rot_kp: 400.0, rot_kd: 40.0}

stopping:                # π_stop: CoP modulation on the new support foot, trailing leg lifted
  _target_: pushrec.controllers.stopping.StoppingControlSystem
  com_height: 0.92       # m
  cop_gain: 2.0          # β (DCM law)
  cmp:                   # capture before attitude: when the CoP law is clamped to the sole,
    enabled: true        # the torso PD may not pull the CMP back toward the sole's centre...
    max_offset: 0.05     # m: ...and it is placed up to this far beyond the edge (hip strategy)
    max_tilt: 20.0       # degrees: beyond this torso tilt the PD has its way again
  lift_time: 0.25        # s, to lift the trailing leg
  lift_height: 0.1       # m the trailing sole rises (relative to the torso)
  joint_limit_margin: 0.1  # rad the lifted pose keeps from the joint limits
  joint_kp: 400.0        # 1/s²
  joint_kd: 40.0         # 1/s
  brace_after: 0.03      # s: the new support foot off the floor this long (a bounce lasts one
                         # or two ticks) means the stance is lost; the controller then holds
                         # the posture it had (joint PD, no floor assumed) instead of
                         # commanding a floor wrench that is not there
  brace_kp: 100.0        # 1/s²
  brace_kd: 20.0         # 1/s
  next_step:             # trial.max_steps > 1: when the stance gives up and steps again
    margin: 0.06         # m: the LIPM capture point this far beyond the sole's CoP range
    after: 0.08          # s after touchdown (the impact's transient passes first)
    # The stance after a follow-up step: single (the trailing foot lifted, as after the first
    # step) | double (both feet stay down: "had the robot simply put its trailing foot down
    # next to the new Support Foot, the robot likely would have recovered", paper §VI). Pure
    # LIPM with 3 steps: 116 | 117 of the 180 test pushes (README, "Recovery in more than one step")
    # | auto (double where the capture point at touchdown lies within auto_margin of the two
    # soles' CoP range and outside the new sole's, single elsewhere). auto, stop 43 at the 0.23 s
    # follow-up swing: within 3 steps LIPM / GP / kNN / cubic 163 / 169 / 169 / 171 (single 160 /
    # 169 / 169 / 169); on-line full circle no fall 97.6 / 98.0 / 97.2 / 98.6 % (seeds 0-3);
    # at the 0.37 s follow-up swing 164 / 175 / 171 / 171 (single 164 / 176 / 171 / 171)
    stance: single
    auto_margin: 0.0     # m, stance=auto: both feet down where the capture point at touchdown is
                         # within this of the two soles' CoP range and outside the new sole's
    lift_height: null    # m the trailing sole rises in a stance that may still hand over (not
                         # the last one trial.max_steps allows); null: lift_height above. 0.05
                         # lifts pure LIPM with 3 steps from 161 to 167 of 180 test pushes, but
                         # cubic / GP / kNN from 169 each to 166 / 167 / 166 (stop 40)
    lift_time: null      # s to lift the trailing leg in such a stance; null: lift_time above.
                         # 0.35 / 0.5: on-line full circle, 3 steps, no fall after learning
                         # 98.4 / 97.9 and 97.9 / 97.2 % (seeds 0 / 1) against 97.6 / 98.0 (stop 41)
    double:
      _target_: pushrec.controllers.double_stance.DoubleSupportStance
      cop_gain: 2.0      # β about the midpoint of the two sole centres
