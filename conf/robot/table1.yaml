# The humanoid of the paper's Table I. Table I gives the first seven numbers; the rest is the
# geometry the paper leaves open, chosen to be human-like for a 29 kg, 1.5 m robot.
defaults:
  - base_robot
  - _self_

name: table1
total_mass: 28.84          # kg (Table I)
body_mass: 16.0            # kg (Table I): torso, pelvis, arms and head as one rigid body
leg_mass: 6.42             # kg per leg (Table I)
leg_length: 0.911          # m, hip joint to sole, leg straight (Table I)
standing_com_height: 0.945 # m, both legs straight (Table I); sets the torso CoM height
foot_width: 0.1            # m (Table I)
foot_length: 0.203         # m (Table I)
foot_thickness: 0.03       # m, height of the sole box
ankle_height: 0.05         # m, ankle axes above the sole (ankle above the sole centre)
hip_width: 0.18            # m, between the hip joint centres
thigh_length: 0.44         # m, hip to knee; the shin is the rest of the leg
thigh_radius: 0.05         # m, collision capsule
shin_radius: 0.04          # m, collision capsule
link_com_fraction: 0.4     # thigh and shin CoM at this fraction of their length from the top
torso_size: [0.2, 0.3, 0.55]  # m, depth, width, height of the torso box (sets its inertia)
friction: 1.0              # sole and floor sliding friction (below ~0.8 long steps slip)
spin_friction: 0.005       # m, torsional friction of contacts (MuJoCo)
roll_friction: 0.0001      # m, rolling friction of contacts (MuJoCo)
joint_velocity_limit: 100.0  # rad/s, written to the URDF (no simulator here enforces it)

link_masses:               # kg, one leg; they add up to leg_mass
  hip_yaw: 0.25
  hip_roll: 0.35
  thigh: 2.9
  shin: 1.9
  ankle: 0.12
  foot: 0.9

joints:                    # ranges for the left leg (the right leg is mirrored), degrees
  hip_yaw:     {range_deg: [-40, 40],  torque_limit: 60.0,  damping: 0.2, armature: 0.01}
  hip_roll:    {range_deg: [-35, 45],  torque_limit: 150.0, damping: 0.2, armature: 0.01}
  hip_pitch:   {range_deg: [-110, 40], torque_limit: 150.0, damping: 0.2, armature: 0.01}
  knee:        {range_deg: [0, 140],   torque_limit: 150.0, damping: 0.2, armature: 0.01}
  ankle_pitch: {range_deg: [-45, 45],  torque_limit: 80.0,  damping: 0.2, armature: 0.01}
  ankle_roll:  {range_deg: [-30, 30],  torque_limit: 60.0,  damping: 0.2, armature: 0.01}
