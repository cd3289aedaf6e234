# No capturability margin (the default).
name: none
