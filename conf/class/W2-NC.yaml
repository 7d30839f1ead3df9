# Object class W2-NC: weight W2 (667 g), not careful.
name: W2-NC
weight: 2
careful: false
color: green     # the paper's colour for this class
