# PyBullet physics (DIRECT mode, its own client). Soles and floor take robot.friction.
_target_: pushrec.backends.pybullet.PybulletBackend
timestep: 0.001          # s, physics step
gravity: 9.81            # m/s²
solver_iterations: 50    # constraint solver iterations per step
erp: 0.2                 # error reduction of contacts and joint limits
restitution: 0.0         # no bouncing feet
