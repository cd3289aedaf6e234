# PyBullet physics (DIRECT mode, its own client). Soles and floor take robot.friction.
_target_: pushrec.backends.pybullet.PybulletBackend
timestep: 0.001          # s, physics step
gravity: ${gravity}      # m/s², the one value in conf/config.yaml
solver_iterations: 50    # constraint solver iterations per step
erp: 0.05                # error reduction of contacts and joint limits: at 0.2 the
                         # correction of a deep leg-against-leg penetration (crossing steps)
                         # throws the robot sideways (CoM speed +2 m/s in one step)
restitution: 0.0         # no bouncing feet
