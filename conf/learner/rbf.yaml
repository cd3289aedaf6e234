# The paper's on-line memory (§IV-C): 11 RBF networks chosen by the CoM's distance from the
# support foot (0.03 m each); each 66 × 66 Gaussians 3 cm apart, r = 0.03 m, on the LIPM capture
# point relative to the support foot; update ΔV = K·E·ẋ_final after a failure, K = 0.6.
name: rbf
_target_: pushrec.learners.rbf.RbfMemory
networks: 11
bin_width: 0.03     # m of CoM distance per network
count: 66           # Gaussians per axis (66 × 66 = 4356)
spacing: 0.03       # m
radius: 0.03        # m, r of Eq. 2
learning_gain: 0.6  # K of Eq. 4
max_correction: 0.1   # m, cap on |ΔV| per update (null: Eq. 4 unbounded, as the paper)
anti_windup: 0.05    # m: a foot that landed farther from the desired step: the update starts from
                      # the step taken (null: off, as the paper; README, "On-line learning")
learn_from: single_step  # trial.max_steps > 1, on-line: what a trial teaches the first
                      # step's offset: single_step (only a trial that ended in its first stance;
                      # one that handed over may have failed by its follow-ups) | outcome (the
                      # trial's outcome) | first_step (a hand-over is the first step's failure).
                      # Full circle, 3 steps, no fall after learning, seeds 0-3: 97.9 / 98.6 /
                      # 97.5 / 98.8 % against outcome's 97.6 / 98.0 / 96.9 / 98.0; but with 3
                      # steps single_step leaves ~1 update in 2,000 trials (README, stop 42)
load: null   # a saved learner.npz to start from (checked at start)
