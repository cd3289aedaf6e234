# MuJoCo physics. A contact takes the larger friction of its two geoms: the robot YAML sets the
# soles and the floor alike.
_target_: pushrec.backends.mujoco.MujocoBackend
timestep: 0.001        # s, physics step
gravity: ${gravity}    # m/s², the one value in conf/config.yaml
integrator: implicitfast
cone: elliptic         # friction cone
solver: Newton
iterations: 50         # constraint solver iterations per step
impratio: 1.0          # frictional-to-normal constraint impedance ratio
