# Pure LIPM: the Desired Step Location Calculator adds no offset.
_target_: pushrec.learners.base.NoOffset
load: null   # unused (nothing to load), kept so every learner takes learner.load=PATH
