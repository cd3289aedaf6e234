# No tracking (tracking=none).
enabled: false
uri: ""
artifact_root: ""
experiment: ""
