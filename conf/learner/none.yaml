# Pure LIPM: the Desired Step Location Calculator adds no offset.
name: none                 # the learner's name in summaries and MLflow
_target_: pushrec.learners.base.NoOffset
load: null   # a saved learner.json of learner=none (checked; there is nothing to load)
