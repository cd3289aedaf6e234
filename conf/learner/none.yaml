# Pure LIPM: the Desired Step Location Calculator adds no offset.
name: none                 # the learner's name in summaries and MLflow
_target_: pushrec.learners.base.NoOffset
load: null   # unused (nothing to load), kept so every learner takes learner.load=PATH
