# Pure LIPM: the Desired Step Location Calculator adds no offset.
_target_: pushrec.learners.base.NoOffset
